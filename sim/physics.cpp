#include "sim/physics.h"

#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <map>
#include <memory>

#include "core/params.h"
#include "sim/random.h"

namespace pickcell::sim {
namespace {

// Bullet works best with objects of 0.05 to 10 units; parts are 15-60 mm,
// so one Bullet unit is 10 mm. Hulls are shrunk by the collision margin and
// the margin added back, so resting contacts sit within ~0.01 mm of the mesh.
constexpr double kMmPerUnit = 10.0;
constexpr double kMargin = 0.04;                  // units (0.4 mm)
constexpr double kGravity = 9810.0 / kMmPerUnit;  // units / s^2
constexpr double kDensity = 7.85e-3;              // g / mm^3 (steel); masses only matter relatively
constexpr double kPi = 3.14159265358979323846;

enum Purpose : uint64_t { kKind = 100, kX, kY, kQ1, kQ2, kQ3 };

// Bullet puts an island to sleep once all its bodies have stayed below their
// sleeping thresholds for gDeactivationTime (default 2 s); sleeping bodies
// cost neither collision nor solver time and wake when something hits them.
// 0.5 s is over 200 steps at rest: a part that is really still. Set once,
// at load time, so no thread writes it while another simulates.
const bool kDeactivationTimeSet = [] {
    gDeactivationTime = btScalar(0.5);
    return true;
}();

btTransform toBullet(const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.rotation();
    btTransform out;
    out.setBasis(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                             R(2, 2)));
    const Eigen::Vector3d t = T.translation() / kMmPerUnit;
    out.setOrigin(btVector3(t.x(), t.y(), t.z()));
    return out;
}

Eigen::Isometry3d fromBullet(const btTransform& T) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    const btMatrix3x3& B = T.getBasis();
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R(r, c) = B[r][c];
    }
    // Re-orthonormalise: Bullet's integration drifts by ~1e-7.
    const Eigen::Quaterniond q(R);
    out.linear() = q.normalized().toRotationMatrix();
    out.translation() =
        Eigen::Vector3d(T.getOrigin().x(), T.getOrigin().y(), T.getOrigin().z()) * kMmPerUnit;
    return out;
}

// Centre of mass of a closed mesh: the volume-weighted centroids of the
// tetrahedra (0, a, b, c), c = sum V_t (a + b + c) / 4 / sum V_t.
Eigen::Vector3d centreOfMass(const Mesh& mesh, double* volume_mm3) {
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    double vol = 0.0;
    for (const auto& t : mesh.triangles) {
        const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
        const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
        const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
        const double v = a.dot(b.cross(c)) / 6.0;
        vol += v;
        acc += v * (a + b + c) / 4.0;
    }
    const Eigen::Vector3f size = bounds(mesh).sizes();
    if (vol < 1e-3 * size.prod()) {  // open or inside-out mesh: fall back to the box
        *volume_mm3 = size.prod();
        return bounds(mesh).center().cast<double>();
    }
    *volume_mm3 = vol;
    return acc / vol;
}

// Shrinking a hull splits each corner where more than three faces meet into
// several vertices within ~ the shrink distance of each other; GJK's cost
// grows with the count (a shrunk pin hull has 2.3x the vertices). Welding
// points closer than `radius` (greedy, in input order, so deterministic)
// moves the surface by less than `radius`.
std::vector<btVector3> weld(const btAlignedObjectArray<btVector3>& points, double radius) {
    std::vector<btVector3> out;
    std::vector<int> count;
    for (int i = 0; i < points.size(); ++i) {
        bool merged = false;
        for (std::size_t k = 0; k < out.size() && !merged; ++k) {
            const btVector3 mean = out[k] / btScalar(count[k]);
            if ((mean - points[i]).length() < radius) {
                out[k] += points[i];
                ++count[k];
                merged = true;
            }
        }
        if (!merged) {
            out.push_back(points[i]);
            count.push_back(1);
        }
    }
    for (std::size_t k = 0; k < out.size(); ++k) out[k] /= btScalar(count[k]);
    return out;
}

// A part's collision shape: a compound of its convex pieces about its centre
// of mass (Bullet's body frame B), cached per part name.
struct PartShape {
    std::unique_ptr<btCompoundShape> compound;
    std::vector<std::unique_ptr<btConvexHullShape>> hulls;
    Eigen::Vector3d com_mm = Eigen::Vector3d::Zero();  // in the part frame P
    double mass = 0.0;
    btVector3 inertia{0, 0, 0};
    double radius_mm = 0.0;  // bounding sphere about P's origin
};

std::unique_ptr<PartShape> makeShape(const PartModel& part) {
    auto s = std::make_unique<PartShape>();
    double volume = 0.0;
    s->com_mm = centreOfMass(part.mesh, &volume);
    s->compound = std::make_unique<btCompoundShape>();
    for (const auto& piece : part.convex_pieces) {
        std::vector<double> pts;
        for (const auto& v : piece) {
            const Eigen::Vector3d q = (v.cast<double>() - s->com_mm) / kMmPerUnit;
            pts.insert(pts.end(), {q.x(), q.y(), q.z()});
        }
        btConvexHullComputer hull;
        const btScalar shrunk = hull.compute(pts.data(), 3 * sizeof(double),
                                             static_cast<int>(piece.size()), kMargin, 0.25);
        auto shape = std::make_unique<btConvexHullShape>();
        for (const btVector3& v : weld(hull.vertices, 0.5 * kMargin)) shape->addPoint(v, false);
        shape->recalcLocalAabb();
        shape->setMargin(shrunk > 0 ? shrunk : kMargin);
        btTransform I;
        I.setIdentity();
        s->compound->addChildShape(I, shape.get());
        s->hulls.push_back(std::move(shape));
    }
    s->mass = kDensity * volume;
    s->compound->calculateLocalInertia(s->mass, s->inertia);
    for (const auto& v : part.mesh.vertices)
        s->radius_mm = std::max(s->radius_mm, double(v.norm()));
    return s;
}

// Uniform random rotation (Shoemake 1992) from three uniform draws.
Eigen::Quaterniond randomRotation(double u1, double u2, double u3) {
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return Eigen::Quaterniond(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2),
                              a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3));
}

class World {
  public:
    World(const DropParams& p, const Plate& plate)
        : p_(p),
          plate_(plate),
          dispatcher_(&config_),
          world_(&dispatcher_, &broadphase_, &solver_, &config_) {
        world_.setGravity(btVector3(0, 0, -kGravity));
        world_.getSolverInfo().m_numIterations = 20;
        const Bin& bin = plate.bin;
        const double hx = plate.size_x_mm / 2, hy = plate.size_y_mm / 2;
        addStatic({-hx, -hy, -10}, {hx, hy, 0});
        if (bin.enabled) {
            const double ix = bin.inner_x_mm / 2, iy = bin.inner_y_mm / 2;
            const double t = bin.wall_thickness_mm, h = bin.wall_height_mm;
            addStatic({-ix - t, -iy - t, 0}, {ix + t, -iy, h});
            addStatic({-ix - t, iy, 0}, {ix + t, iy + t, h});
            addStatic({-ix - t, -iy, 0}, {-ix, iy, h});
            addStatic({ix, -iy, 0}, {ix + t, iy, h});
        }
    }

    ~World() {
        for (auto it = bodies_.rbegin(); it != bodies_.rend(); ++it)
            world_.removeRigidBody(it->get());
    }

    const PartShape& shape(const PartModel& part) {
        auto& s = shapes_[part.name];
        if (!s) s = makeShape(part);
        return *s;
    }

    void addPart(const PartModel& part, const Eigen::Isometry3d& T_world_part) {
        const PartShape& s = shape(part);
        Eigen::Isometry3d T_world_body = T_world_part;
        T_world_body.translate(s.com_mm);
        btRigidBody::btRigidBodyConstructionInfo info(s.mass, nullptr, s.compound.get(), s.inertia);
        info.m_startWorldTransform = toBullet(T_world_body);
        setMaterial(info);
        info.m_linearDamping = 0.05;
        info.m_angularDamping = 0.8;
        info.m_linearSleepingThreshold = 0.3;   // units / s = 3 mm/s
        info.m_angularSleepingThreshold = 0.3;  // rad / s
        auto body = std::make_unique<btRigidBody>(info);
        // Continuous collision for thin parts falling fast: sweep a sphere
        // when a step moves the body by more than a quarter of a 2.5 mm washer.
        body->setCcdMotionThreshold(0.0);
        body->setCcdSweptSphereRadius(0.1);
        world_.addRigidBody(body.get());
        parts_.push_back(body.get());
        com_.push_back(s.com_mm);
        names_.push_back(part.name);
        bodies_.push_back(std::move(body));
    }

    void step() {
        world_.stepSimulation(btScalar(p_.time_step_s), 0, btScalar(p_.time_step_s));
        time_ += p_.time_step_s;
    }

    // Every part sleeps, or has fallen off the plate (it would fall forever).
    bool asleep() const {
        for (int i = 0; i < size(); ++i) {
            if (parts_[i]->isActive() && !fallen(i)) return false;
        }
        return true;
    }

    bool fallen(int i) const {
        return (plate_.T_world_plate.inverse() * pose(i).translation()).z() < -50.0;
    }

    Eigen::Isometry3d pose(int i) const {
        Eigen::Isometry3d T = fromBullet(parts_[i]->getWorldTransform());
        T.translate(-com_[i]);
        return T;
    }

    // Highest point of the parts so far, in the plate frame (mm).
    double top() const {
        double z = 0.0;
        for (const btRigidBody* b : parts_) {
            btVector3 lo, hi;
            b->getAabb(lo, hi);
            const Eigen::Vector3d hi_mm = Eigen::Vector3d(hi.x(), hi.y(), hi.z()) * kMmPerUnit;
            z = std::max(z, (plate_.T_world_plate.inverse() * hi_mm).z());
        }
        return z;
    }

    int size() const { return static_cast<int>(parts_.size()); }
    const std::string& name(int i) const { return names_[i]; }
    double time() const { return time_; }

    // Parts faster than 5 mm/s or 0.1 rad/s that are still on the plate.
    std::vector<int> moving() const {
        std::vector<int> out;
        for (int i = 0; i < size(); ++i) {
            const btRigidBody* b = parts_[i];
            if (fallen(i)) continue;
            if (b->getLinearVelocity().length() > 0.5 || b->getAngularVelocity().length() > 0.1) {
                out.push_back(i);
            }
        }
        return out;
    }
    bool quiet() const { return moving().empty(); }

    // Runs until every part sleeps or has been quiet for 0.3 s, or max_time_s;
    // true if the parts came to rest.
    bool settle() {
        double quiet_s = 0.0;
        while (time_ < p_.max_time_s) {
            step();
            quiet_s = quiet() ? quiet_s + p_.time_step_s : 0.0;
            if (asleep() || quiet_s >= 0.3) return true;
        }
        return false;
    }

  private:
    // Bullet combines the coefficients of a contact's two bodies by their
    // product; every body gets the square root so each contact gets the value.
    void setMaterial(btRigidBody::btRigidBodyConstructionInfo& info) const {
        info.m_friction = std::sqrt(p_.friction);
        info.m_restitution = std::sqrt(p_.restitution);
        info.m_rollingFriction = std::sqrt(p_.rolling_friction);
        info.m_spinningFriction = 0.0;
    }

    void addStatic(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
        // btBoxShape keeps its margin inside the half extents: the top is exact.
        const Eigen::Vector3d half = (hi - lo) / 2 / kMmPerUnit;
        auto box = std::make_unique<btBoxShape>(btVector3(half.x(), half.y(), half.z()));
        Eigen::Isometry3d T = plate_.T_world_plate;
        T.translate((hi + lo) / 2);
        btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, box.get());
        info.m_startWorldTransform = toBullet(T);
        setMaterial(info);
        auto body = std::make_unique<btRigidBody>(info);
        world_.addRigidBody(body.get());
        statics_.push_back(std::move(box));
        bodies_.push_back(std::move(body));
    }

    DropParams p_;
    Plate plate_;
    btDefaultCollisionConfiguration config_;
    btCollisionDispatcher dispatcher_;
    btDbvtBroadphase broadphase_;
    btSequentialImpulseConstraintSolver solver_;
    btDiscreteDynamicsWorld world_;
    std::map<std::string, std::unique_ptr<PartShape>> shapes_;
    std::vector<std::unique_ptr<btBoxShape>> statics_;
    std::vector<std::unique_ptr<btRigidBody>> bodies_;
    std::vector<btRigidBody*> parts_;
    std::vector<Eigen::Vector3d> com_;
    std::vector<std::string> names_;
    double time_ = 0.0;
};

// The settled parts that are still on the plate (or in the bin).
SceneResult collect(const World& world, const Scene& base, bool settled) {
    SceneResult out;
    out.scene = base;
    out.scene.parts.clear();
    const Eigen::Isometry3d T_plate_world = base.plate.T_world_plate.inverse();
    for (int i = 0; i < world.size(); ++i) {
        const Eigen::Isometry3d T = world.pose(i);
        const Eigen::Vector3d c = T_plate_world * T.translation();
        if (std::abs(c.x()) > base.plate.size_x_mm / 2 ||
            std::abs(c.y()) > base.plate.size_y_mm / 2 || c.z() < -5.0) {
            ++out.lost_parts;
            continue;
        }
        out.scene.parts.push_back({world.name(i), T});
    }
    out.settled = settled;
    out.simulated_s = world.time();
    std::string still;
    for (int i : world.moving()) still += " " + std::to_string(i) + ":" + world.name(i);
    out.message = std::string(settled ? "came to rest" : "still moving (" + still + " )") +
                  " after " + std::to_string(world.time()) + " s simulated; " +
                  std::to_string(out.scene.parts.size()) + " parts on the plate, " +
                  std::to_string(out.lost_parts) + " fell off";
    return out;
}

}  // namespace

SceneResult generateScene(const PartLibrary& library, const DropParams& p, uint64_t seed,
                          const std::vector<std::string>& kinds_in, const Plate& plate_in) {
    SceneResult out;
    std::string error;
    if (!isValid(p, &error)) {
        out.message = "invalid drop parameters: " + error;
        return out;
    }
    const std::vector<std::string> kinds = kinds_in.empty() ? library.names() : kinds_in;
    for (const std::string& k : kinds) {
        if (!library.contains(k)) {
            out.message = "unknown part '" + k + "'";
            return out;
        }
    }
    Scene scene;
    scene.seed = seed;
    scene.plate = plate_in;
    scene.plate.bin.enabled = scene.plate.bin.enabled || p.bin;
    const Eigen::Vector3d c = scene.plate.T_world_plate.translation();
    scene.plate.T_world_plate =
        platePose({c.x(), c.y()}, p.plate_tilt_x_deg * kPi / 180, p.plate_tilt_y_deg * kPi / 180);
    double rx = p.region_x_mm / 2, ry = p.region_y_mm / 2;
    if (scene.plate.bin.enabled) {
        rx = std::min(rx, scene.plate.bin.inner_x_mm / 2);
        ry = std::min(ry, scene.plate.bin.inner_y_mm / 2);
    }
    World world(p, scene.plate);
    std::vector<Eigen::Vector3d> placed;  // separated: centres and radii (x, y, r)
    for (int i = 0; i < p.parts; ++i) {
        const std::string& kind =
            kinds[static_cast<std::size_t>(uniform(seed, i, 0, kKind) * kinds.size())];
        const PartModel& part = library.at(kind);
        const double r = world.shape(part).radius_mm;
        const Eigen::Quaterniond q = randomRotation(
            uniform(seed, i, 0, kQ1), uniform(seed, i, 0, kQ2), uniform(seed, i, 0, kQ3));
        const double mx = std::max(0.0, rx - r), my = std::max(0.0, ry - r);
        double x = 0, y = 0, z = 0;
        if (p.placement == "separated") {
            bool found = false;
            for (int attempt = 0; attempt < 500 && !found; ++attempt) {
                x = (2 * uniform(seed, i, attempt, kX) - 1) * mx;
                y = (2 * uniform(seed, i, attempt, kY) - 1) * my;
                found = true;
                for (const auto& o : placed) {
                    if (std::hypot(x - o.x(), y - o.y()) < r + o.z() + p.gap_mm) found = false;
                }
            }
            if (!found) break;  // the region is full
            placed.emplace_back(x, y, r);
            z = r + 0.5;
        } else {
            x = (2 * uniform(seed, i, 0, kX) - 1) * mx;
            y = (2 * uniform(seed, i, 0, kY) - 1) * my;
            z = world.top() + p.drop_height_mm + r;
        }
        Eigen::Isometry3d T_plate_part = Eigen::Isometry3d::Identity();
        T_plate_part.translate(Eigen::Vector3d(x, y, z));
        T_plate_part.rotate(q);
        world.addPart(part, scene.plate.T_world_plate * T_plate_part);
        if (p.placement == "pile") {
            for (double t = 0; t < p.spawn_interval_s; t += p.time_step_s) world.step();
        }
    }
    const bool settled = world.settle();
    out = collect(world, scene, settled);
    if (world.size() < p.parts) {
        out.message += "; placed only " + std::to_string(world.size()) + " of " +
                       std::to_string(p.parts) + " (no room left for separated parts)";
    }
    return out;
}

SceneResult settleScene(const Scene& scene, const PartLibrary& library, const DropParams& p) {
    SceneResult out;
    std::string error;
    if (!isValid(p, &error)) {
        out.message = "invalid drop parameters: " + error;
        return out;
    }
    World world(p, scene.plate);
    for (const ScenePart& part : scene.parts) {
        if (!library.contains(part.name)) {
            out.message = "unknown part '" + part.name + "'";
            return out;
        }
        world.addPart(library.at(part.name), part.T_world_part);
    }
    const bool settled = world.settle();
    return collect(world, scene, settled);
}

SceneResult removePart(const Scene& scene, int index, const PartLibrary& library,
                       const DropParams& p) {
    if (index < 0 || index >= static_cast<int>(scene.parts.size())) {
        SceneResult out;
        out.message = "no part " + std::to_string(index) + " in a scene of " +
                      std::to_string(scene.parts.size());
        return out;
    }
    Scene rest = scene;
    rest.parts.erase(rest.parts.begin() + index);
    return settleScene(rest, library, p);
}

}  // namespace pickcell::sim
