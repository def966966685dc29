#pragma once
// A cluster as the matcher sees it: a window of the scene's organised grid
// holding only the cluster's cells, with surface normals, a projection from
// 3D into the grid and, for every window cell, the nearest cluster cell.
// Built once per cluster and shared (read-only) by every template.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/range_map.h"
#include "matching/matching_params.h"

namespace pickcell {

// Maps a point to fractional (col, row) of the scene grid. Fitted per cluster:
//   orthographic (height map):  col = ax * x + bx,        row = ay * y + by
//   pinhole (camera cloud):     col = ax * x / z + bx,    row = ay * y / z + by
// whichever predicts the cluster's own cells better (least squares).
struct GridProjection {
    bool pinhole = false;
    double ax = 0.0, bx = 0.0, ay = 0.0, by = 0.0;
    double rms_cells = 0.0;           // fit residual over the cluster's cells
    double cell_mm = 0.0;             // mean cell size at the cluster, mm
    double dx_mm = 0.0, dy_mm = 0.0;  // cell size along x and y at the cluster, mm

    Eigen::Vector2d project(const Eigen::Vector3d& p) const {
        const double u = pinhole ? p.x() / p.z() : p.x();
        const double v = pinhole ? p.y() / p.z() : p.y();
        return {ax * u + bx, ay * v + by};
    }
    // The scene cell p projects into, rounded to the nearest: false if there
    // is none (a NaN, or more than 1e7 cells off: a pose far off, whose int
    // conversion would overflow). floor(x + 0.5): std::lround is a library
    // call and showed in the profile.
    bool cell(const Eigen::Vector3d& p, int* row, int* col) const {
        const Eigen::Vector2d uv = project(p);
        if (!(std::abs(uv.x()) <= 1e7 && std::abs(uv.y()) <= 1e7)) return false;  // NaN too
        *col = static_cast<int>(std::floor(uv.x() + 0.5));
        *row = static_cast<int>(std::floor(uv.y() + 0.5));
        return true;
    }
    // +1 if a larger z is nearer the sensor (scanner above the plate), -1 for a camera.
    double towardSensor() const { return pinhole ? -1.0 : 1.0; }
};

// The sensor's viewing geometry in the scene frame, for the shadows a part
// casts on itself (cover_check.h: selfShadowed); height maps only.
struct SensorShadows {
    bool modelled = false;
    double camera_rise = 1.0;  // cot(camera angle): a camera ray's rise per mm toward the camera
    int camera_side = 1;       // +1: the camera looks down from +y
    double laser_x_mm = 0.0;   // the laser fan's origin ...
    double laser_z_mm = 0.0;   // ... and height, 0: no laser shadow
};

struct ClusterView {
    bool ok = false;                             // false: too few cells or a degenerate grid
    int row0 = 0, col0 = 0, rows = 0, cols = 0;  // window in scene cells
    CellBox cells_box;                           // the valid cells' extent, scene cells
    std::vector<Eigen::Vector3f> points;         // rows * cols, NaN outside the cluster
    std::vector<Eigen::Vector3f> normals;        // unit, NaN where no plane could be fitted
    std::vector<int32_t> nearest;                // window index of the nearest cluster cell
    // Signed distance to the footprint's outline, in cells, per window cell:
    // negative inside, positive outside, zero on the cells' borders (centre of
    // a last cell: -0.5). Interpolated bilinearly, it places an outline in the
    // plane to a fraction of a cell (icp.cpp).
    std::vector<float> outline_distance;
    GridProjection projection;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    std::size_t count = 0;       // cluster cells
    double top_z = 0.0;          // highest z of the cluster, mm
    double footprint_mm2 = 0.0;  // area of its cells (height maps; 0 for a camera cloud)
    // The whole scene, for disparity cells the cluster lacks but a neighbouring
    // surface of the scene supplies within join_tolerance_mm of the template
    // (disparity.h); null or 0 = the cluster alone.
    const RangeMap* scene = nullptr;
    double join_tolerance_mm = 0.0;
    // A template cell farther from the sensor than most of its 8 neighbours
    // by more than this holds a point the template's own surface hides
    // (disparity.h); 0 = off.
    double hidden_step_mm = 0.0;
    SensorShadows shadows;

    bool valid(int i) const { return !std::isnan(points[i].z()); }
    // Window index of the cell (row, col) in scene coordinates, -1 outside the window.
    int windowIndex(int row, int col) const {
        const int r = row - row0, c = col - col0;
        return (r < 0 || c < 0 || r >= rows || c >= cols) ? -1 : r * cols + c;
    }
};

// Builds the view of `cells` of `scene` (method.md §4 aligns each template to
// such a cluster). Needs at least 16 valid cells.
ClusterView makeClusterView(const RangeMap& scene, const CellIndices& cells,
                            const MatchingParams& params);

}  // namespace pickcell
