#include "segmentation/selection.h"

#include <algorithm>
#include <cmath>

namespace pickcell {
namespace {

struct InBox {
    int points = 0;
    double sum_z = 0.0;
};

InBox pointsInBox(const RangeMap& map, const CellIndices& cells, const CellBox& box) {
    InBox in;
    for (CellIndex i : cells) {
        const int r = map.rowOf(i), c = map.colOf(i);
        if (r < box.row_min || r > box.row_max || c < box.col_min || c > box.col_max) continue;
        ++in.points;
        in.sum_z += map[i].z;
    }
    return in;
}

}  // namespace

bool boxesOverlap(const CellBox& a, const CellBox& b, CellBox* overlap) {
    if (a.empty() || b.empty()) return false;
    CellBox o{std::max(a.row_min, b.row_min), std::min(a.row_max, b.row_max),
              std::max(a.col_min, b.col_min), std::min(a.col_max, b.col_max)};
    if (o.empty()) return false;
    if (overlap) *overlap = o;
    return true;
}

Selection selectClusters(const RangeMap& map, const std::vector<CellIndices>& clusters,
                         const SelectionParams& params) {
    Selection out;
    const int n = static_cast<int>(clusters.size());
    out.selected.assign(n, 1);
    out.occluded_by.assign(n, {});
    if (!params.enabled) {
        out.ok = true;
        out.message = "selection disabled";
        return out;
    }
    std::vector<CellBox> boxes(n);
    for (int i = 0; i < n; ++i) boxes[i] = boundingBox(map, clusters[i]);
    for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
            CellBox o;
            if (!boxesOverlap(boxes[i], boxes[j], &o)) continue;
            const int m = params.overlap_margin;
            o = {o.row_min - m, o.row_max + m, o.col_min - m, o.col_max + m};
            const InBox a = pointsInBox(map, clusters[i], o);
            const InBox b = pointsInBox(map, clusters[j], o);
            if (a.points < params.min_overlap_points || b.points < params.min_overlap_points) {
                continue;
            }
            ++out.compared_pairs;
            const double za = a.sum_z / a.points, zb = b.sum_z / b.points;
            // Side by side at one height (rotated bars whose boxes overlap): no winner.
            if (!(std::abs(za - zb) > params.min_height_mm)) continue;
            Occlusion occ;
            const bool i_up = za > zb;
            occ.upper = i_up ? i : j;
            occ.lower = i_up ? j : i;
            occ.overlap = o;
            occ.upper_points = i_up ? a.points : b.points;
            occ.lower_points = i_up ? b.points : a.points;
            occ.upper_mean_z = i_up ? za : zb;
            occ.lower_mean_z = i_up ? zb : za;
            out.selected[occ.lower] = 0;
            out.occluded_by[occ.lower].push_back(occ.upper);
            out.occlusions.push_back(occ);
        }
    }
    for (auto& by : out.occluded_by) std::sort(by.begin(), by.end());
    const int kept = static_cast<int>(std::count(out.selected.begin(), out.selected.end(), 1));
    out.ok = true;
    out.message = std::to_string(kept) + " of " + std::to_string(n) + " clusters selected";
    return out;
}

}  // namespace pickcell
