#include "sim/parts.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace pickcell::sim {
namespace {

using Vec2 = Eigen::Vector2d;
using Piece = std::vector<Eigen::Vector3f>;
constexpr double kPi = 3.14159265358979323846;
// Collision shapes need far fewer facets than rendering: 24 segments keep the
// chord error of a 15 mm radius at 15 (1 - cos(pi / 24)) = 0.13 mm, and the
// simulation's cost grows with the hull's vertex count.
constexpr int kCollisionSegments = 24;

Symmetry discrete(const Eigen::Vector3d& axis, int order) {
    return {Symmetry::Kind::kDiscrete, axis, order};
}
Symmetry continuous(const Eigen::Vector3d& axis) { return {Symmetry::Kind::kContinuous, axis, 0}; }

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Ear clipping of a simple counter-clockwise polygon: O(n^3), fine for the
// handful of corners of a bracket profile.
std::vector<Eigen::Vector3i> triangulate(const std::vector<Vec2>& poly) {
    std::vector<int> idx(poly.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
    std::vector<Eigen::Vector3i> out;
    while (idx.size() > 3) {
        const std::size_t n = idx.size();
        bool clipped = false;
        for (std::size_t i = 0; i < n && !clipped; ++i) {
            const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
            if (cross2(poly[b] - poly[a], poly[c] - poly[b]) <= 0) continue;  // reflex corner
            bool empty = true;
            for (int k : idx) {
                if (k == a || k == b || k == c) continue;
                const Vec2& p = poly[k];
                if (cross2(poly[b] - poly[a], p - poly[a]) >= 0 &&
                    cross2(poly[c] - poly[b], p - poly[b]) >= 0 &&
                    cross2(poly[a] - poly[c], p - poly[c]) >= 0) {
                    empty = false;
                    break;
                }
            }
            if (!empty) continue;
            out.emplace_back(a, b, c);
            idx.erase(idx.begin() + static_cast<long>(i));
            clipped = true;
        }
        assert(clipped && "polygon is not simple and counter-clockwise");
        if (!clipped) break;
    }
    if (idx.size() == 3) out.emplace_back(idx[0], idx[1], idx[2]);
    return out;
}

// Side walls between two copies (bottom at z0, top at z1) of a closed loop
// whose vertices are mesh indices b[i] and t[i]; outward for a CCW loop.
void addWalls(Mesh& m, const std::vector<int>& b, const std::vector<int>& t, bool reversed) {
    const std::size_t n = b.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        if (!reversed) {
            m.triangles.emplace_back(b[i], b[j], t[j]);
            m.triangles.emplace_back(b[i], t[j], t[i]);
        } else {
            m.triangles.emplace_back(b[j], b[i], t[i]);
            m.triangles.emplace_back(b[j], t[i], t[j]);
        }
    }
}

std::vector<int> addLoop(Mesh& m, const std::vector<Vec2>& loop, double z) {
    std::vector<int> ids;
    for (const Vec2& p : loop) {
        ids.push_back(static_cast<int>(m.vertices.size()));
        m.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                static_cast<float>(z));
    }
    return ids;
}

Piece prismPoints(const std::vector<Vec2>& loop, double z0, double z1) {
    Piece p;
    for (double z : {z0, z1}) {
        for (const Vec2& q : loop) p.emplace_back(float(q.x()), float(q.y()), float(z));
    }
    return p;
}

std::vector<Vec2> circle(double r, int n) {
    std::vector<Vec2> out;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * kPi * i / n;
        out.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    return out;
}

std::vector<Vec2> rect(double u0, double v0, double u1, double v1) {
    return {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
}

// Convex pieces of a ring: `sectors` hulls of consecutive loop vertices. The
// hull of a sector of angle a covers the hole by r_i (1 - cos(a/2)) at most.
std::vector<Piece> ringPieces(const std::vector<Vec2>& outer, const std::vector<Vec2>& inner,
                              double height, int sectors) {
    const int n = static_cast<int>(outer.size());
    std::vector<Piece> pieces;
    for (int s = 0; s < sectors; ++s) {
        std::vector<Vec2> pts;
        for (int i = s * n / sectors; i <= (s + 1) * n / sectors; ++i) {
            pts.push_back(outer[i % n]);
            pts.push_back(inner[i % n]);
        }
        pieces.push_back(prismPoints(pts, 0.0, height));
    }
    return pieces;
}

// Slabs of a solid of revolution between consecutive z cuts: the hull of
// the rings inside each slab.
std::vector<Piece> revolvedPieces(const Mesh& m, const std::vector<double>& cuts) {
    std::vector<Piece> pieces;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        Piece p;
        for (const auto& v : m.vertices) {
            if (v.z() < cuts[k] - 1e-4 || v.z() > cuts[k + 1] + 1e-4) continue;
            if (v.head<2>().norm() < 1e-6 && !p.empty() && (p.back() - v).norm() < 1e-6) continue;
            p.push_back(v);
        }
        pieces.push_back(p);
    }
    return pieces;
}

// Moves the part frame to the centre of the bounding box (frame P).
PartModel finish(std::string name, Mesh mesh, std::vector<Piece> pieces,
                 std::vector<Symmetry> symmetries) {
    const Eigen::Vector3f c = bounds(mesh).center();
    for (auto& v : mesh.vertices) v -= c;
    for (auto& piece : pieces) {
        for (auto& v : piece) v -= c;
    }
    return {std::move(name), std::move(mesh), std::move(pieces), std::move(symmetries)};
}

// (u, v, w) -> (u, -w, v): a rotation of +90 deg about x that stands a
// profile drawn in (u, v) up in the x-z plane.
Mesh standUp(Mesh m) {
    for (auto& p : m.vertices) p = Eigen::Vector3f(p.x(), -p.z(), p.y());
    return m;
}
Piece standUp(Piece p) {
    for (auto& v : p) v = Eigen::Vector3f(v.x(), -v.z(), v.y());
    return p;
}

}  // namespace

std::vector<Eigen::Matrix3d> discreteSymmetryGroup(const std::vector<Symmetry>& symmetries) {
    std::vector<Eigen::Matrix3d> group = {Eigen::Matrix3d::Identity()};
    for (std::size_t k = 0; k < group.size() && group.size() < 200; ++k) {
        for (const Symmetry& s : symmetries) {
            if (s.kind != Symmetry::Kind::kDiscrete) continue;
            const Eigen::Matrix3d g =
                group[k] *
                Eigen::AngleAxisd(2 * M_PI / s.order, s.axis.normalized()).toRotationMatrix();
            const bool known =
                std::any_of(group.begin(), group.end(),
                            [&](const Eigen::Matrix3d& h) { return (h - g).norm() < 1e-6; });
            if (!known) group.push_back(g);
        }
    }
    return group;
}

std::string toString(const std::vector<Symmetry>& symmetries) {
    if (symmetries.empty()) return "none";
    std::ostringstream s;
    for (std::size_t i = 0; i < symmetries.size(); ++i) {
        const Symmetry& sym = symmetries[i];
        if (i) s << " ";
        s << (sym.kind == Symmetry::Kind::kContinuous ? std::string("cinf")
                                                      : "c" + std::to_string(sym.order));
        s << "(" << sym.axis.x() << "," << sym.axis.y() << "," << sym.axis.z() << ")";
    }
    return s.str();
}

Mesh revolve(const std::vector<Vec2>& profile, int segments) {
    Mesh m;
    const int n = static_cast<int>(profile.size());
    for (int j = 0; j < segments; ++j) {
        const double a = 2 * kPi * j / segments;
        for (const Vec2& p : profile) {
            m.vertices.emplace_back(float(p.x() * std::cos(a)), float(p.x() * std::sin(a)),
                                    float(p.y()));
        }
    }
    // Quad (j, i) - (j+1, i) - (j+1, i+1) - (j, i+1): outward for a CCW profile.
    // Corners on the axis give zero-area triangles, which rays never hit.
    for (int j = 0; j < segments; ++j) {
        const int j1 = (j + 1) % segments;
        for (int i = 0; i < n; ++i) {
            const int i1 = (i + 1) % n;
            const int A = j * n + i, B = j1 * n + i, C = j1 * n + i1, D = j * n + i1;
            m.triangles.emplace_back(A, B, C);
            m.triangles.emplace_back(A, C, D);
        }
    }
    return m;
}

Mesh extrude(const std::vector<Vec2>& polygon, double depth) {
    Mesh m;
    const std::vector<int> b = addLoop(m, polygon, 0.0);
    const std::vector<int> t = addLoop(m, polygon, depth);
    addWalls(m, b, t, false);
    for (const auto& tri : triangulate(polygon)) {
        m.triangles.emplace_back(t[tri[0]], t[tri[1]], t[tri[2]]);
        m.triangles.emplace_back(b[tri[0]], b[tri[2]], b[tri[1]]);
    }
    return m;
}

Mesh extrudeRing(const std::vector<Vec2>& outer, const std::vector<Vec2>& inner, double height) {
    assert(outer.size() == inner.size());
    Mesh m;
    const auto ob = addLoop(m, outer, 0.0), ot = addLoop(m, outer, height);
    const auto ib = addLoop(m, inner, 0.0), it = addLoop(m, inner, height);
    addWalls(m, ob, ot, false);
    addWalls(m, ib, it, true);
    const std::size_t n = outer.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        m.triangles.emplace_back(ot[i], ot[j], it[j]);
        m.triangles.emplace_back(ot[i], it[j], it[i]);
        m.triangles.emplace_back(ob[j], ob[i], ib[i]);
        m.triangles.emplace_back(ob[j], ib[i], ib[j]);
    }
    return m;
}

// Tessellation: 256 segments keep the chord error of a 15 mm radius below
// r (1 - cos(pi / 256)) = 0.0011 mm, far under one 0.06 mm range count.
PartModel makeWasher() {  // M12 washer: 30 mm outside, 13 mm hole, 2.5 mm thick
    const auto outer = circle(15.0, 256), inner = circle(6.5, 256);
    return finish(
        "washer", extrudeRing(outer, inner, 2.5),
        ringPieces(circle(15.0, kCollisionSegments), circle(6.5, kCollisionSegments), 2.5, 12),
        {continuous(Eigen::Vector3d::UnitZ()), discrete(Eigen::Vector3d::UnitX(), 2)});
}

PartModel makePin() {  // 10 mm x 40 mm dowel pin with 0.8 mm chamfers
    const std::vector<Vec2> profile = {{0, 0}, {4.2, 0}, {5, 0.8}, {5, 39.2}, {4.2, 40}, {0, 40}};
    return finish("pin", revolve(profile, 256), {revolve(profile, kCollisionSegments).vertices},
                  {continuous(Eigen::Vector3d::UnitZ()), discrete(Eigen::Vector3d::UnitX(), 2)});
}

PartModel makeDisc() {  // solid 28 mm disc, 5 mm thick, 0.5 mm chamfers
    const std::vector<Vec2> profile = {{0, 0}, {13.5, 0}, {14, 0.5}, {14, 4.5}, {13.5, 5}, {0, 5}};
    return finish("disc", revolve(profile, 256), {revolve(profile, kCollisionSegments).vertices},
                  {continuous(Eigen::Vector3d::UnitZ()), discrete(Eigen::Vector3d::UnitX(), 2)});
}

PartModel makeBox() {  // 40 x 25 x 12 mm block
    const auto r = rect(0, 0, 40, 25);
    return finish("box", extrude(r, 12), {prismPoints(r, 0, 12)},
                  {discrete(Eigen::Vector3d::UnitX(), 2), discrete(Eigen::Vector3d::UnitY(), 2),
                   discrete(Eigen::Vector3d::UnitZ(), 2)});
}

PartModel makeLBracket() {  // arms 40 and 25 mm, 4 mm sheet, 20 mm wide
    const std::vector<Vec2> profile = {{0, 0}, {40, 0}, {40, 4}, {4, 4}, {4, 25}, {0, 25}};
    return finish("l_bracket", standUp(extrude(profile, 20)),
                  {standUp(prismPoints(rect(0, 0, 40, 4), 0, 20)),
                   standUp(prismPoints(rect(0, 4, 4, 25), 0, 20))},
                  {});
}

PartModel makeTPart() {  // 45 x 6 mm bar on an 8 x 24 mm stem, 20 mm wide
    const std::vector<Vec2> profile = {{-4, 0},    {4, 0},      {4, 24},     {22.5, 24},
                                       {22.5, 30}, {-22.5, 30}, {-22.5, 24}, {-4, 24}};
    return finish("t_part", standUp(extrude(profile, 20)),
                  {standUp(prismPoints(rect(-4, 0, 4, 24), 0, 20)),
                   standUp(prismPoints(rect(-22.5, 24, 22.5, 30), 0, 20))},
                  {discrete(Eigen::Vector3d::UnitZ(), 2)});
}

// M16-like nut: 24 mm across flats, 13 mm bore, 10 mm high. The hexagon is
// sampled at the bore's angles, r(phi) = a / cos((phi mod 60 deg) - 30 deg),
// so both loops have the same count and the corners (phi = k 60 deg) are samples.
PartModel makeHexNut() {
    auto hexagon = [](int n) {
        std::vector<Vec2> outer;
        for (int i = 0; i < n; ++i) {
            const double phi = 2 * kPi * i / n;
            const double r = 12.0 / std::cos(std::fmod(phi, kPi / 3) - kPi / 6);
            outer.emplace_back(r * std::cos(phi), r * std::sin(phi));
        }
        return outer;
    };
    const int n = 192, nc = 24;  // multiples of 12: corners and sector ends are samples
    return finish("hex_nut", extrudeRing(hexagon(n), circle(6.5, n), 10),
                  ringPieces(hexagon(nc), circle(6.5, nc), 10, 12),
                  {discrete(Eigen::Vector3d::UnitZ(), 6), discrete(Eigen::Vector3d::UnitX(), 2)});
}

// Symmetric free-form part: a knob of revolution, 28 mm base disc, a neck of
// radius 7 and a spherical head of radius 10 centred at z = 20. The neck meets
// the head where sqrt(100 - (z - 20)^2) = 7, i.e. z = 20 - sqrt(51).
static std::vector<Vec2> knobProfile(int transition_steps, int head_steps) {
    const double z_neck = 20.0 - std::sqrt(51.0);
    std::vector<Vec2> profile = {{0, 0}, {13.5, 0}, {14, 0.5}, {14, 4}};
    for (int k = 1; k <= transition_steps; ++k) {  // smoothstep from r 14 at z 4 to r 7 at z 8
        const double s = double(k) / transition_steps, w = s * s * (3 - 2 * s);
        profile.emplace_back(14 - 7 * w, 4 + 4 * s);
    }
    profile.emplace_back(7, z_neck);
    for (int k = 1; k < head_steps; ++k) {
        const double z = z_neck + (30 - z_neck) * k / head_steps;
        profile.emplace_back(std::sqrt(std::max(0.0, 100 - (z - 20) * (z - 20))), z);
    }
    profile.emplace_back(0, 30);
    return profile;
}

PartModel makeKnob() {
    const double z_neck = 20.0 - std::sqrt(51.0);
    return finish("knob", revolve(knobProfile(8, 48), 192),
                  revolvedPieces(revolve(knobProfile(2, 8), kCollisionSegments),
                                 {0, 4, 8, z_neck, 18, 24, 30}),
                  {continuous(Eigen::Vector3d::UnitZ())});
}

// Asymmetric free-form part: an ellipsoid (radii 24, 15, 10 mm) with fixed
// low-order bumps r = r_ell (1 + f(theta, phi)); the odd terms of f break
// every symmetry.
static Mesh blobMesh(int nt, int np) {
    Mesh m;
    auto point = [nt](int i, double t, double p) {
        const double st = (i == 0 || i == nt) ? 0.0 : std::sin(t);  // exact poles: a closed mesh
        const double f = 0.10 * st * std::sin(2 * t + 0.4) * std::cos(p - 0.3) +
                         0.07 * std::cos(3 * p + 1.1) * st + 0.05 * st * std::cos(p) * std::cos(t);
        const Eigen::Vector3d d(24 * st * std::cos(p), 15 * st * std::sin(p), 10 * std::cos(t));
        return Eigen::Vector3f(((1 + f) * d).cast<float>());
    };
    for (int i = 0; i <= nt; ++i) {
        for (int j = 0; j < np; ++j) m.vertices.push_back(point(i, kPi * i / nt, 2 * kPi * j / np));
    }
    for (int i = 0; i < nt; ++i) {
        for (int j = 0; j < np; ++j) {
            const int j1 = (j + 1) % np;
            const int A = i * np + j, B = (i + 1) * np + j, C = (i + 1) * np + j1, D = i * np + j1;
            m.triangles.emplace_back(A, B, C);
            m.triangles.emplace_back(A, C, D);
        }
    }
    return m;
}

PartModel makeBlob() { return finish("blob", blobMesh(96, 192), {blobMesh(8, 12).vertices}, {}); }

PartModel loadPart(const std::string& name, const std::string& path,
                   const std::vector<Symmetry>& symmetries) {
    Mesh mesh = loadMesh(path);
    Piece hull = mesh.vertices;
    return finish(name, std::move(mesh), {std::move(hull)}, symmetries);
}

PartLibrary PartLibrary::standard() {
    PartLibrary lib;
    for (auto make : {makeWasher, makePin, makeBox, makeLBracket, makeHexNut, makeTPart, makeKnob,
                      makeBlob, makeDisc}) {
        lib.add(make());
    }
    return lib;
}

void PartLibrary::add(PartModel part) {
    const std::string name = part.name;
    parts_[name] = std::move(part);
}

const PartModel& PartLibrary::at(const std::string& name) const {
    const auto it = parts_.find(name);
    if (it == parts_.end()) throw Error("unknown part '" + name + "'");
    return it->second;
}

std::vector<std::string> PartLibrary::names() const {
    std::vector<std::string> out;
    for (const auto& [name, part] : parts_) out.push_back(name);
    return out;
}

}  // namespace pickcell::sim
