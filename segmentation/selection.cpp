#include "segmentation/selection.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/scratch.h"

namespace pickcell {
namespace {

// Cells strictly increasing (row-major, no duplicate): pointsInBox may then
// search the box's rows.
bool rowMajor(const CellIndices& cells) {
    return std::adjacent_find(cells.begin(), cells.end(), std::greater_equal<CellIndex>()) ==
           cells.end();
}

struct InBox {
    int points = 0;
    double sum_z = 0.0;
};

// Points of the cluster inside the box, z summed in list order. Of sorted
// cells only those in the box's rows can be inside: a binary search finds them.
InBox pointsInBox(const RangeMap& map, const CellIndices& cells, bool sorted, const CellBox& box) {
    const int cols = map.cols();
    CellIndex begin = 0, end = static_cast<CellIndex>(cells.size());
    if (sorted) {
        const CellIndex first = std::max(box.row_min, 0) * cols;
        const CellIndex last = std::min(box.row_max + 1, map.rows()) * cols;  // one past
        begin = static_cast<CellIndex>(std::lower_bound(cells.begin(), cells.end(), first) -
                                       cells.begin());
        end = static_cast<CellIndex>(std::lower_bound(cells.begin() + begin, cells.end(), last) -
                                     cells.begin());
    }
    InBox in;
    forEachRowCol(cells, begin, end, cols, [&](CellIndex i, int r, int c) {
        if (r < box.row_min || r > box.row_max || c < box.col_min || c > box.col_max) return;
        ++in.points;
        in.sum_z += map[i].z;
    });
    return in;
}

// The contact search: a multi-source breadth-first growth from every growing
// cluster at once through the bridge cells; owner = the cluster whose front
// reached a cell first, gap = bridge cells from it. Two fronts (or a front and
// a cluster) meeting with gap_a + gap_b <= max gap is a contact. 16-bit owners
// and 8-bit gaps: 3 bytes a cell of map-sized arrays.
constexpr uint16_t kUnowned = 0xFFFF, kObject = 0xFFFE;  // owner codes above the clusters'

// A cell of a front and its column: its neighbours' follow without a division.
struct Front {
    CellIndex cell;
    int col;
};

// Owners before the growth: each cluster's cells, kObject for the other
// object cells, kUnowned for the rest.
void labelCells(const std::vector<CellIndices>& clusters, const CellIndices* object_cells,
                std::vector<uint16_t>& owner) {
    if (object_cells) {
        for (CellIndex i : *object_cells) owner[static_cast<std::size_t>(i)] = kObject;
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k])
            owner[static_cast<std::size_t>(i)] = static_cast<uint16_t>(k);
    }
}

// Fronts start at the boundary cells of the clusters that grow (a cell whose
// 4 neighbours are all its own cluster's can reach nothing).
void startFronts(const RangeMap& map, const std::vector<CellIndices>& clusters,
                 const std::vector<uint8_t>* grow, const std::vector<uint16_t>& owner,
                 std::vector<Front>& queue) {
    const int rows = map.rows(), cols = map.cols();
    queue.clear();
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        if (grow && !(*grow)[k]) continue;
        const CellIndices& cells = clusters[k];
        forEachRowCol(cells, 0, static_cast<CellIndex>(cells.size()), cols,
                  [&](CellIndex i, int r, int c) {
                      const bool inner = r > 0 && r + 1 < rows && c > 0 && c + 1 < cols &&
                                         owner[i - cols] == k && owner[i + cols] == k &&
                                         owner[i - 1] == k && owner[i + 1] == k;
                      if (!inner) queue.push_back({i, c});
                  });
    }
}

// The fronts' cells are scattered over the map and their points mostly not
// in cache: the search waits on memory. Asking early for the three rows of
// the entry this far ahead in the queue overlaps the waits.
constexpr std::size_t kPrefetchAhead = 32;

// Grows the fronts in the queue up to gap `reach`, appending every contact.
void growFronts(const RangeMap& map, int max_gap, int reach, std::vector<uint16_t>& owner,
                std::vector<uint8_t>& gap, std::vector<Front>& queue,
                std::vector<std::pair<int, int>>& pairs) {
    const CellIndex cols = map.cols(), last_row = static_cast<CellIndex>(map.size()) - cols;
    for (std::size_t head = 0; head < queue.size(); ++head) {
        // Inline: GCC 12 deletes a call of a void helper that only prefetches.
        if (head + kPrefetchAhead < queue.size()) {
            const CellIndex f = queue[head + kPrefetchAhead].cell;
            __builtin_prefetch(&map[f].z);
            if (f >= cols) __builtin_prefetch(&map[f - cols].z);
            if (f < last_row) __builtin_prefetch(&map[f + cols].z);
        }
        const auto [i, c] = queue[head];
        const int a = owner[i], d = gap[i];
        // Up, down, left, right; off the map a neighbour is the cell itself: its
        // own owner, no contact, no growth.
        const Front neighbours[4] = {{i >= cols ? i - cols : i, c},
                                     {i < last_row ? i + cols : i, c},
                                     {c > 0 ? i - 1 : i, c > 0 ? c - 1 : c},
                                     {c + 1 < cols ? i + 1 : i, c + 1 < cols ? c + 1 : c}};
        for (const Front& f : neighbours) {
            const CellIndex n = f.cell;
            const int b = owner[n];
            if (b < kObject) {
                if (b != a && d + gap[n] <= max_gap)
                    pairs.emplace_back(std::min(a, b), std::max(a, b));
            } else if (d < reach && (b == kObject || !map[n].valid())) {
                owner[n] = static_cast<uint16_t>(a);
                gap[n] = static_cast<uint8_t>(d + 1);
                queue.push_back(f);
            }
        }
    }
}

// touchingPairs, and with growing_only the pairs of two growing clusters only
// (and maybe some, not all, with a non-growing one), for less work. Why the
// fronts may then stop at gap R = (M + 1) / 2 (M = max gap): the growth is one
// breadth-first search from all growing clusters' boundaries, so a reached
// cell's gap is its distance from the nearest of them, and adjacent reached
// cells differ by at most 1. A contact between two growing clusters is two
// adjacent cells, gaps d and e with |d - e| <= 1 and d + e <= M, so both gaps
// are <= R; a cell at gap R + 1 is in none (R + R + 1 > M). Cells up to R are
// reached in the same order with the same owners. Only a non-growing cluster
// (gap 0, no front of its own) is met further out.
std::vector<std::pair<int, int>> contactPairs(const RangeMap& map,
                                              const std::vector<CellIndices>& clusters,
                                              const CellIndices* object_cells, int max_gap_cells,
                                              const std::vector<uint8_t>* grow, bool growing_only) {
    std::vector<std::pair<int, int>> pairs;
    if (clusters.size() >= kObject) {  // more clusters than owner codes: compare every pair
        for (int i = 0; i < static_cast<int>(clusters.size()); ++i) {
            for (int j = i + 1; j < static_cast<int>(clusters.size()); ++j)
                pairs.emplace_back(i, j);
        }
        return pairs;
    }
    // Reused between calls (core/scratch.h), the queue too.
    thread_local std::vector<uint16_t> owner_buffer;
    thread_local std::vector<uint8_t> gap_buffer;
    thread_local std::vector<Front> queue;
    std::vector<uint16_t>& owner = scratch(owner_buffer, map.size(), kUnowned);
    std::vector<uint8_t>& gap = scratch(gap_buffer, map.size(), uint8_t{0});
    const int max_gap = std::min(max_gap_cells, 255);
    const int reach = growing_only ? (max_gap + 1) / 2 : max_gap;
    labelCells(clusters, object_cells, owner);
    startFronts(map, clusters, grow, owner, queue);
    growFronts(map, max_gap, reach, owner, gap, queue, pairs);
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    return pairs;
}

}  // namespace

std::vector<std::pair<int, int>> touchingPairs(const RangeMap& map,
                                               const std::vector<CellIndices>& clusters,
                                               const CellIndices* object_cells, int max_gap_cells,
                                               const std::vector<uint8_t>* grow) {
    // With every cluster growing, every pair is one of growing clusters.
    return contactPairs(map, clusters, object_cells, max_gap_cells, grow, grow == nullptr);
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
    std::vector<uint8_t> sorted(n);
    for (int i = 0; i < n; ++i) {
        boxes[i] = boundingBox(map, clusters[i]);
        sorted[i] = rowMajor(clusters[i]);
    }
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
        // Pairs with a cluster whose box meets no other are never compared: the
        // cheaper search for pairs of growing clusters suffices.
        touching =
            contactPairs(map, clusters, object_cells, params.max_contact_gap_cells, &grow, true);
    }
    for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
            if (by_contact &&
                !std::binary_search(touching.begin(), touching.end(), std::make_pair(i, j)))
                continue;
            CellBox o;
            if (!boxesOverlap(boxes[i], boxes[j], &o)) continue;
            o = o.grown(params.overlap_margin);
            const InBox a = pointsInBox(map, clusters[i], sorted[i], o);
            const InBox b = pointsInBox(map, clusters[j], sorted[j], o);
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
