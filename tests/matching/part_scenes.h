#pragma once
// Test-only scenes: analytic parts rendered as a profile scanner sees them
// (height map on a regular grid, z quantised, seeded noise, plate removed),
// with the true pose of every part. The simulator in sim/ will replace this.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/range_map.h"
#include "templates/template.h"

namespace pickcell::test {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A part as its top surface: height above the plate at (x, y) of the part
// frame, NaN outside the footprint. `radius` bounds the footprint.
struct Part {
    std::string name;
    std::function<double(double, double)> height;
    double radius = 0.0;
    std::string symmetry = "none";
};

// Top edges chamfered by c: the height falls linearly within c of the boundary
// (distance d inside), like a deburred part; gives the ICP sloped edges.
inline double chamfer(double h, double d, double c) { return d < c ? h - (c - d) : h; }

inline Part box(double a, double b, double h) {  // a x b footprint, c2 about z
    return {"box",
            [=](double x, double y) {
                const double d = std::min(a / 2 - std::abs(x), b / 2 - std::abs(y));
                return d < 0 ? kNaN : chamfer(h, d, 1.0);
            },
            std::hypot(a, b) / 2, "c2:z"};
}

inline Part cylinder(double r, double h) {  // standing, continuous about z
    return {"cylinder",
            [=](double x, double y) {
                const double d = r - std::hypot(x, y);
                return d < 0 ? kNaN : chamfer(h, d, 1.0);
            },
            r, "continuous:z"};
}

// L footprint: a 30 x 8 bar and a 8 x 22 leg; the leg stands 4 mm higher.
inline Part lShape() {
    return {"l_shape",
            [](double x, double y) {
                const bool bar = std::abs(x) <= 15 && y >= -10 && y <= -2;
                const bool leg = x >= -15 && x <= -7 && y >= -10 && y <= 12;
                if (!bar && !leg) return kNaN;
                return leg ? 12.0 : 8.0;
            },
            21.0, "none"};
}

// Wedge 26 x 16 rising from 6 to 12 mm along x, with an off-centre dome.
inline Part wedge() {
    return {"wedge",
            [](double x, double y) {
                const double d = std::min(13 - std::abs(x), 8 - std::abs(y));
                if (d < 0) return kNaN;
                double z = chamfer(9.0 + 3.0 * x / 13.0, d, 0.8);
                const double r2 = (x - 6) * (x - 6) + (y - 3) * (y - 3);
                if (r2 < 16) z += std::sqrt(16 - r2) * 0.75;
                return z;
            },
            16.0, "none"};
}

// A square pyramid (16 x 16 mm base, 2 to 10 mm high): square and |x|, |y|
// symmetric, so a quarter turn about z gives the same surface (c4 about z).
// match_sim_test uses it as the part no template describes.
inline Part pyramid() {
    return {"pyramid",
            [](double x, double y) {
                const double d = 8 - std::max(std::abs(x), std::abs(y));
                return d < 0 ? kNaN : 1.0 * d + 2.0;
            },
            12.0, "c4:z"};
}

struct Placed {
    int part = 0;  // index into the scene's part list
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();  // yaw + translation
};

struct Sensor {
    double x_spacing = 0.15, y_spacing = 0.2, z_step = 0.06, noise = 0.02;  // mm
};

struct Scene {
    RangeMap map;
    std::vector<CellIndices> clusters;  // one per placed part (its visible cells)
};

// Renders the topmost surface of the placed parts on a rows x cols grid with
// origin (x0, y0); cell (r, c) at (x0 + c dx, y0 + r dy).
inline Scene render(const std::vector<Part>& parts, const std::vector<Placed>& placed, int rows,
                    int cols, double x0, double y0, const Sensor& s, uint32_t seed) {
    Scene out;
    out.map = RangeMap(rows, cols);
    out.map.grid = {x0, s.x_spacing, y0, s.y_spacing};
    out.clusters.resize(placed.size());
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, s.noise);
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
            const Eigen::Vector3d w(x0 + c * s.x_spacing, y0 + r * s.y_spacing, 0.0);
            double top = kNaN;
            int who = -1;
            for (std::size_t k = 0; k < placed.size(); ++k) {
                const Eigen::Isometry3d& T = placed[k].T_world_part;
                if ((w.head<2>() - T.translation().head<2>()).norm() >
                    parts[placed[k].part].radius + 1)
                    continue;
                const Eigen::Vector3d p = T.inverse() * w;
                const double h = parts[placed[k].part].height(p.x(), p.y());
                if (!std::isnan(h) && (std::isnan(top) || h + T.translation().z() > top)) {
                    top = h + T.translation().z(), who = static_cast<int>(k);
                }
            }
            const double n = noise(rng);  // drawn for every cell: same stream for any scene
            if (who < 0) continue;
            Point3f& p = out.map.at(r, c);
            p.x = static_cast<float>(w.x());
            p.y = static_cast<float>(w.y());
            p.z = static_cast<float>(std::round((top + n) / s.z_step) * s.z_step);
            out.clusters[who].push_back(out.map.index(r, c));
        }
    }
    return out;
}

// The part alone at R = I, t = 0 on its own grid (offset by a fraction of a
// cell from the scene's), cut to its footprint: what teaching would store.
inline Template makeTemplate(const Part& part, int id, const Sensor& s, uint32_t seed) {
    const double r = part.radius + 1;
    const int cols = static_cast<int>(2 * r / s.x_spacing),
              rows = static_cast<int>(2 * r / s.y_spacing);
    Placed p;
    const Scene sc =
        render({part}, {p}, rows, cols, -r + 0.37 * s.x_spacing, -r + 0.61 * s.y_spacing, s, seed);
    Template t;
    t.part = part.name;
    t.id = id;
    t.map = masked(sc.map, sc.clusters[0]);
    t.symmetry = *parseSymmetry(part.symmetry);
    Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
    grasp.translation() = Eigen::Vector3d(0, 0, part.height(0, 0) > 0 ? part.height(0, 0) : 0);
    t.grasps.push_back(grasp);
    return t;
}

inline Eigen::Isometry3d pose(double yaw_rad, double x, double y, double z = 0.0) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

}  // namespace pickcell::test
