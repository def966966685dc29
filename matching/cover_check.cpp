#include "matching/cover_check.h"

#include <cmath>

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

std::unordered_map<CellIndex, double> templateTop(
    const RangeMap& scene, const GridProjection& proj,
    const std::vector<Eigen::Vector3f>& template_points, const Eigen::Isometry3d& T_world_part) {
    const double up = proj.towardSensor();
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
    return top;
}

double explainedPercent(const RangeMap& scene, const std::unordered_map<CellIndex, double>& top,
                        double up, const CellIndices& cells, double margin_mm) {
    if (cells.empty()) return 0.0;
    const int cols = scene.cols();
    std::size_t explained = 0;
    for (CellIndex i : cells) {
        const Point3f& s = scene[i];
        if (!s.valid()) continue;
        const int row = scene.rowOf(i), col = scene.colOf(i);
        const CellIndex around[5] = {i, row > 0 ? i - cols : i,
                                     row + 1 < scene.rows() ? i + cols : i, col > 0 ? i - 1 : i,
                                     col + 1 < cols ? i + 1 : i};
        for (CellIndex n : around) {
            const auto it = top.find(n);
            if (it != top.end() && std::abs(up * s.z - it->second) <= margin_mm) {
                ++explained;
                break;
            }
        }
    }
    return 100.0 * static_cast<double>(explained) / static_cast<double>(cells.size());
}

CoverCheck checkCover(const RangeMap& scene, const ClusterView& cluster,
                      const std::vector<Eigen::Vector3f>& template_points,
                      const Eigen::Isometry3d& T_world_part, double margin_mm,
                      const std::vector<Eigen::Vector3f>& silhouette) {
    CoverCheck out;
    const double up = cluster.projection.towardSensor();
    const std::unordered_map<CellIndex, double> top =
        templateTop(scene, cluster.projection, template_points, T_world_part);
    // Something else's surface above the part's top at a cell: cover.
    auto coveredAt = [&](CellIndex i, double h) {
        const Point3f& s = scene[i];
        if (!s.valid() || !(up * s.z > h + margin_mm)) return false;
        const int row = scene.rowOf(i), col = scene.colOf(i);
        const int w = cluster.windowIndex(row, col);
        if (w >= 0 && cluster.valid(w)) return false;  // the part itself
        return onSurface(scene, row, col);
    };
    out.footprint_cells = static_cast<int>(top.size());
    for (const auto& [i, h] : top) {
        const Point3f& s = scene[i];
        if (!s.valid()) {
            ++out.unseen_cells;
            continue;
        }
        if (up * s.z < h - margin_mm && onSurface(scene, scene.rowOf(i), scene.colOf(i)))
            ++out.seen_through_cells;
        if (silhouette.empty() && coveredAt(i, h)) ++out.covered_cells;
    }
    if (silhouette.empty()) return out;
    const std::unordered_map<CellIndex, double> outline =
        templateTop(scene, cluster.projection, silhouette, T_world_part);
    const int cols = scene.cols();
    for (const auto& [i, h] : outline) {
        const int row = scene.rowOf(i), col = scene.colOf(i);
        if (row == 0 || col == 0 || row + 1 == scene.rows() || col + 1 == cols) continue;
        const bool inner = outline.count(i - 1) && outline.count(i + 1) &&
                           outline.count(i - cols) && outline.count(i + cols);
        if (!inner) continue;
        ++out.silhouette_cells;
        if (!scene[i].valid()) ++out.silhouette_unseen_cells;
        if (coveredAt(i, h)) ++out.covered_cells;
    }
    return out;
}

}  // namespace pickcell
