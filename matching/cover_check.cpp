#include "matching/cover_check.h"

#include <cmath>
#include <unordered_map>

namespace pickcell {
namespace {

// A surface, not a speck: at least 3 of the 8 neighbours (a corner has 3) lie within 1 mm of
// the cell. Stray outliers and lone mixed points over a part are no cover.
bool onSurface(const RangeMap& scene, int row, int col) {
    const float z = scene.at(row, col).z;
    int near = 0;
    for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
            const int r = row + dr, c = col + dc;
            if ((dr == 0 && dc == 0) || r < 0 || c < 0 || r >= scene.rows() || c >= scene.cols())
                continue;
            const Point3f& q = scene.at(r, c);
            near += q.valid() && std::abs(q.z - z) <= 1.0f ? 1 : 0;
        }
    }
    return near >= 3;
}

}  // namespace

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
        if (!s.valid()) {
            ++out.unseen_cells;
            continue;
        }
        const int row = scene.rowOf(i), col = scene.colOf(i);
        if (up * s.z < h - margin_mm && onSurface(scene, row, col)) ++out.seen_through_cells;
        const int w = cluster.windowIndex(row, col);
        if (w >= 0 && cluster.valid(w)) continue;  // the part itself
        if (up * s.z > h + margin_mm && onSurface(scene, row, col)) ++out.covered_cells;
    }
    return out;
}

}  // namespace pickcell
