#include "segmentation/restoration.h"

#include <algorithm>
#include <limits>

#include "core/scratch.h"
#include "segmentation/clustering.h"

namespace pickcell {

Restoration restoreClusters(const RangeMap& map, const CellIndices& object_cells,
                            const std::vector<CellIndices>& clusters,
                            const ClusteringParams& metric, const RestorationParams& params) {
    Restoration out;
    if (!params.enabled) {
        out.clusters = clusters;
        out.ok = true;
        out.message = "restoration disabled";
        return out;
    }
    const int rows = map.rows(), cols = map.cols();
    const float d = static_cast<float>(metric.distance_mm), d2 = d * d;
    // owner: cluster number; -1 unowned object cell; -2 not an object cell.
    // Map-sized, reused between calls (core/scratch.h).
    thread_local std::vector<int32_t> owner_buffer;
    thread_local std::vector<uint8_t> queued_buffer;
    std::vector<int32_t>& owner = scratch(owner_buffer, map.size(), int32_t{-2});
    for (CellIndex i : object_cells) owner[i] = -1;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k]) owner[i] = static_cast<int32_t>(k);
    }
    // Visits the 8-neighbours of u inside the map.
    auto neighbours = [&](CellIndex u, auto&& visit) {
        const int r = map.rowOf(u), c = map.colOf(u);
        for (int r2 = std::max(0, r - 1); r2 <= std::min(rows - 1, r + 1); ++r2) {
            for (int c2 = std::max(0, c - 1); c2 <= std::min(cols - 1, c + 1); ++c2) {
                if (r2 != r || c2 != c) visit(r2 * cols + c2);
            }
        }
    };
    // Step 1 looks at every unowned cell; step t + 1 only at the unowned
    // neighbours of the cells that joined at step t (any other unowned cell saw
    // the same owners at step t and did not join).
    CellIndices candidates;
    for (CellIndex i : object_cells) {
        if (owner[i] == -1) candidates.push_back(i);
    }
    std::vector<uint8_t>& queued = scratch(queued_buffer, map.size(), uint8_t{0});
    std::vector<std::pair<CellIndex, int32_t>> joins;
    for (int step = 1; step <= params.max_steps && !candidates.empty(); ++step) {
        joins.clear();
        for (CellIndex u : candidates) {
            queued[u] = 0;
            float best = d2;
            int32_t best_owner = -1;
            neighbours(u, [&](CellIndex v) {
                const int32_t o = owner[v];
                if (o < 0) return;
                const float dv = clusterDistance2(map[u], map[v], metric);
                if (dv < best || (dv == best && best_owner >= 0 && o < best_owner)) {
                    best = dv;
                    best_owner = o;
                }
            });
            if (best_owner >= 0) joins.emplace_back(u, best_owner);
        }
        if (joins.empty()) break;
        for (const auto& [u, o] : joins) owner[u] = o;
        out.regained += static_cast<int>(joins.size());
        out.steps = step;
        candidates.clear();
        for (const auto& join : joins) {
            neighbours(join.first, [&](CellIndex v) {
                if (owner[v] == -1 && !queued[v]) {
                    queued[v] = 1;
                    candidates.push_back(v);
                }
            });
        }
    }
    out.clusters.assign(clusters.size(), {});
    std::vector<std::size_t> sizes(clusters.size(), 0);
    for (CellIndex i : object_cells) {
        if (owner[i] >= 0) ++sizes[owner[i]];
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) out.clusters[k].reserve(sizes[k]);
    for (CellIndex i : object_cells) {
        if (owner[i] >= 0) {
            out.clusters[owner[i]].push_back(i);
        } else {
            ++out.unclaimed;
        }
    }
    // Row-major object cells (what subtractPlate gives) fill each cluster in order.
    if (!std::is_sorted(object_cells.begin(), object_cells.end())) {
        for (auto& cl : out.clusters) std::sort(cl.begin(), cl.end());
    }
    out.ok = true;
    out.message =
        std::to_string(out.regained) + " cells regained in " + std::to_string(out.steps) + " steps";
    return out;
}

}  // namespace pickcell
