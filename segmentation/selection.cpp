#include "segmentation/selection.h"

#include <algorithm>
#include <cmath>

#include "core/scratch.h"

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

std::vector<std::pair<int, int>> touchingPairs(const RangeMap& map,
                                               const std::vector<CellIndices>& clusters,
                                               const CellIndices* object_cells, int max_gap_cells,
                                               const std::vector<uint8_t>* grow) {
    const int rows = map.rows(), cols = map.cols();
    const std::size_t n_cells = static_cast<std::size_t>(rows) * cols;
    // Multi-source breadth-first growth from every growing cluster at once
    // through the bridge cells; owner = the cluster whose front reached a cell
    // first, gap = bridge cells from it. Two fronts (or a front and a cluster) meeting with
    // gap_a + gap_b <= max_gap_cells is a contact. 16-bit owners and 8-bit
    // gaps: these maps are the stage's whole cost (fresh pages), 3 bytes a cell.
    constexpr uint16_t kUnowned = 0xFFFF, kObject = 0xFFFE;
    std::vector<std::pair<int, int>> pairs;
    if (clusters.size() >= kObject) {  // more clusters than owner codes: compare every pair
        for (int i = 0; i < static_cast<int>(clusters.size()); ++i) {
            for (int j = i + 1; j < static_cast<int>(clusters.size()); ++j)
                pairs.emplace_back(i, j);
        }
        return pairs;
    }
    thread_local std::vector<uint16_t> owner_buffer;  // reused (core/scratch.h)
    thread_local std::vector<uint8_t> gap_buffer;
    std::vector<uint16_t>& owner = scratch(owner_buffer, n_cells, kUnowned);
    std::vector<uint8_t>& gap = scratch(gap_buffer, n_cells, uint8_t{0});
    const int max_gap = std::min(max_gap_cells, 255);
    if (object_cells) {
        for (CellIndex i : *object_cells) owner[static_cast<std::size_t>(i)] = kObject;
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k])
            owner[static_cast<std::size_t>(i)] = static_cast<uint16_t>(k);
    }
    // Fronts start at the boundary cells of the clusters that grow (a cell
    // whose 4 neighbours are all its own cluster's can reach nothing).
    std::vector<CellIndex> queue;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        if (grow && !(*grow)[k]) continue;
        for (CellIndex cell : clusters[k]) {
            const std::size_t i = static_cast<std::size_t>(cell);
            const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
            const bool inner = r > 0 && r + 1 < rows && c > 0 && c + 1 < cols &&
                               owner[i - cols] == k && owner[i + cols] == k && owner[i - 1] == k &&
                               owner[i + 1] == k;
            if (!inner) queue.push_back(cell);
        }
    }
    for (std::size_t head = 0; head < queue.size(); ++head) {
        const std::size_t i = static_cast<std::size_t>(queue[head]);
        const int a = owner[i], d = gap[i];
        const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
        const std::size_t neighbours[4] = {r > 0 ? i - cols : i, r + 1 < rows ? i + cols : i,
                                           c > 0 ? i - 1 : i, c + 1 < cols ? i + 1 : i};
        for (const std::size_t n : neighbours) {
            const int b = owner[n];
            if (b < kObject) {
                if (b != a && d + gap[n] <= max_gap)
                    pairs.emplace_back(std::min(a, b), std::max(a, b));
            } else if (d < max_gap && (b == kObject || !map[n].valid())) {
                owner[n] = static_cast<uint16_t>(a);
                gap[n] = static_cast<uint8_t>(d + 1);
                queue.push_back(static_cast<CellIndex>(n));
            }
        }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    return pairs;
}

Selection selectClusters(const RangeMap& map, const std::vector<CellIndices>& clusters,
                         const SelectionParams& params, const CellIndices* object_cells) {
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
    const bool by_contact = params.max_contact_gap_cells > 0;
    std::vector<std::pair<int, int>> touching;
    if (by_contact) {
        // Only clusters whose box meets another's can be compared at all.
        std::vector<uint8_t> grow(n, 0);
        for (int i = 0; i < n; ++i) {
            for (int j = i + 1; j < n; ++j) {
                if (boxesOverlap(boxes[i], boxes[j])) grow[i] = grow[j] = 1;
            }
        }
        touching = touchingPairs(map, clusters, object_cells, params.max_contact_gap_cells, &grow);
    }
    for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
            if (by_contact &&
                !std::binary_search(touching.begin(), touching.end(), std::make_pair(i, j)))
                continue;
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
