#include "matching/cover_check.h"

#include <cmath>
#include <unordered_map>

namespace pickcell {

CoverCheck checkCover(const RangeMap& scene, const ClusterView& cluster,
                      const std::vector<Eigen::Vector3f>& template_points,
                      const Eigen::Isometry3d& T_world_part, double margin_mm) {
    CoverCheck out;
    const GridProjection& proj = cluster.projection;
    const double up = proj.towardSensor();
    // Per footprint cell the template's surface nearest the sensor: what a
    // vertical ray would meet first if the part were alone.
    std::unordered_map<CellIndex, double> top;
    for (const Eigen::Vector3f& q : template_points) {
        const Eigen::Vector3d p = T_world_part * q.cast<double>();
        const Eigen::Vector2d uv = proj.project(p);
        if (!uv.allFinite()) continue;
        const long col = std::lround(uv.x()), row = std::lround(uv.y());
        if (row < 0 || col < 0 || row >= scene.rows() || col >= scene.cols()) continue;
        const CellIndex i = scene.index(static_cast<int>(row), static_cast<int>(col));
        const double h = up * p.z();
        auto [it, inserted] = top.emplace(i, h);
        if (!inserted && h > it->second) it->second = h;
    }
    out.footprint_cells = static_cast<int>(top.size());
    for (const auto& [i, h] : top) {
        const Point3f& s = scene[i];
        if (!s.valid()) continue;
        const int w = cluster.windowIndex(scene.rowOf(i), scene.colOf(i));
        if (w >= 0 && cluster.valid(w)) continue;  // the part itself
        if (up * s.z > h + margin_mm) ++out.covered_cells;
    }
    return out;
}

}  // namespace pickcell
