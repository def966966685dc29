#include "segmentation/restoration.h"

#include <algorithm>
#include <limits>

#include "core/scratch.h"
#include "segmentation/clustering.h"

namespace pickcell {
namespace {

// Owner codes of a cell: a cluster number (>= 0), or one of these.
constexpr int32_t kUnowned = -1;    // object cell no cluster holds yet
constexpr int32_t kNotObject = -2;  // plate or missing: never joins, never owns
constexpr int32_t kQueued = -3;     // unowned, already a candidate of the next step

// The cluster unowned cell u joins this step, or -1: among its owned neighbours
// v with D(u, v) < d_ThE the smallest D, then the smallest cluster number.
template <class Owner>
int32_t joiningOwner(const RangeMap& map, const std::vector<Owner>& owner, CellIndex u,
                     const ClusteringParams& metric, float d2) {
    float best = d2;
    int32_t best_owner = -1;
    const Point3f pu = map[u];
    forEachNeighbour8(u, map.rows(), map.cols(), [&](CellIndex v) {
        const int32_t o = owner[v];
        if (o < 0) return;
        const float dv = clusterDistance2(pu, map[v], metric);
        if (dv < best || (dv == best && best_owner >= 0 && o < best_owner)) {
            best = dv;
            best_owner = o;
        }
    });
    return best_owner;
}

// Step 0: every cluster owns its cells (selected or not, so occluded
// neighbours keep theirs); the other object cells are unowned. Returns those,
// the candidates of step 1, gathered without a branch: every cell is written,
// the count advances for the unowned ones.
template <class Owner>
void startOwners(const RangeMap& map, const CellIndices& object_cells,
                 const std::vector<CellIndices>& clusters, std::vector<Owner>& owner,
                 CellIndices& candidates) {
    scratch(owner, map.size(), static_cast<Owner>(kNotObject));
    for (CellIndex i : object_cells) owner[i] = kUnowned;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k]) owner[i] = static_cast<Owner>(k);
    }
    candidates.resize(object_cells.size());
    std::size_t n = 0;
    for (CellIndex i : object_cells) {
        candidates[n] = i;
        n += owner[i] == kUnowned;
    }
    candidates.resize(n);
}

// The candidates are scattered over the map and their points mostly not in
// cache (the filter ran in between): the steps wait on memory. Asking early
// for the three rows around the candidate this far ahead overlaps the waits.
constexpr std::size_t kPrefetchAhead = 32;

// The joins of one step, (cell, cluster), against the owners before it: all
// joins of a step happen at once.
template <class Owner>
void findJoins(const RangeMap& map, std::vector<Owner>& owner, const CellIndices& candidates,
               const ClusteringParams& metric, float d2,
               std::vector<std::pair<CellIndex, int32_t>>& joins) {
    const CellIndex cols = map.cols(), last_row = static_cast<CellIndex>(map.size()) - cols;
    joins.clear();
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        // Inline: GCC 12 deletes a call of a void helper that only prefetches.
        if (k + kPrefetchAhead < candidates.size()) {
            const CellIndex f = candidates[k + kPrefetchAhead];
            __builtin_prefetch(&map[f]);
            if (f >= cols) __builtin_prefetch(&map[f - cols]);
            if (f < last_row) __builtin_prefetch(&map[f + cols]);
        }
        const CellIndex u = candidates[k];
        owner[u] = kUnowned;  // no longer queued
        const int32_t o = joiningOwner(map, owner, u, metric, d2);
        if (o >= 0) joins.emplace_back(u, o);
    }
}

// The candidates of the next step: the unowned neighbours of the cells that
// just joined, each once. Any other unowned cell sees the same owners as in
// this step, in which it did not join.
template <class Owner>
void nextCandidates(const RangeMap& map, std::vector<Owner>& owner,
                    const std::vector<std::pair<CellIndex, int32_t>>& joins,
                    CellIndices& candidates) {
    candidates.clear();
    for (const auto& join : joins) {
        forEachNeighbour8(join.first, map.rows(), map.cols(), [&](CellIndex v) {
            if (owner[v] == kUnowned) {
                owner[v] = kQueued;
                candidates.push_back(v);
            }
        });
    }
}

// Grows the clusters over the unowned object cells (the rule of restoration.h)
// and fills out's clusters and counts. owner: map-sized, any content; Owner
// holds every cluster number (int16_t, half the memory traffic, when it can).
template <class Owner>
void restore(const RangeMap& map, const CellIndices& object_cells,
             const std::vector<CellIndices>& clusters, const ClusteringParams& metric,
             const RestorationParams& params, std::vector<Owner>& owner, Restoration& out) {
    const float d = static_cast<float>(metric.distance_mm), d2 = d * d;
    // Reused between calls like the owners (fresh pages, core/scratch.h).
    thread_local CellIndices candidates;
    thread_local std::vector<std::pair<CellIndex, int32_t>> joins;
    startOwners(map, object_cells, clusters, owner, candidates);
    std::vector<std::size_t> joined(clusters.size(), 0);  // cells each cluster regained
    for (int step = 1; step <= params.max_steps && !candidates.empty(); ++step) {
        findJoins(map, owner, candidates, metric, d2, joins);
        if (joins.empty()) break;
        for (const auto& [u, o] : joins) {
            owner[u] = static_cast<Owner>(o);
            ++joined[o];
        }
        out.regained += static_cast<int>(joins.size());
        out.steps = step;
        nextCandidates(map, owner, joins, candidates);
    }
    // A cluster ends with at most its own cells and those it regained: reserve
    // that instead of counting in another pass over the object cells.
    out.clusters.assign(clusters.size(), {});
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        out.clusters[k].reserve(clusters[k].size() + joined[k]);
    }
    for (CellIndex i : object_cells) {
        if (owner[i] >= 0) {
            out.clusters[owner[i]].push_back(i);
        } else {
            ++out.unclaimed;
        }
    }
}

}  // namespace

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
    // Map-sized, reused between calls (core/scratch.h).
    thread_local std::vector<int16_t> owner16_buffer;
    thread_local std::vector<int32_t> owner32_buffer;
    if (clusters.size() <= static_cast<std::size_t>(std::numeric_limits<int16_t>::max())) {
        restore(map, object_cells, clusters, metric, params, owner16_buffer, out);
    } else {
        restore(map, object_cells, clusters, metric, params, owner32_buffer, out);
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

std::vector<CellIndices> unclaimedClusters(const RangeMap& map, const CellIndices& object_cells,
                                           const std::vector<CellIndices>& restored,
                                           const ClusteringParams& metric) {
    thread_local std::vector<uint8_t> claimed_buffer;
    std::vector<uint8_t>& claimed = scratch(claimed_buffer, map.size(), uint8_t{0});
    for (const CellIndices& cluster : restored) {
        for (CellIndex i : cluster) claimed[static_cast<std::size_t>(i)] = 1;
    }
    CellIndices rest;
    for (CellIndex i : object_cells) {
        if (!claimed[static_cast<std::size_t>(i)]) rest.push_back(i);
    }
    if (rest.empty()) return {};
    // A group touching a cluster is a face its restoration did not reach
    // (a step over d_ThE): a fragment at best, left unclaimed. Only whole
    // surfaces apart from every cluster become clusters.
    std::vector<CellIndices> out;
    for (CellIndices& group : euclideanClusters(map, rest, metric).clusters) {
        const bool touches = std::any_of(group.begin(), group.end(), [&](CellIndex i) {
            bool any = false;
            forEachNeighbour8(i, map.rows(), map.cols(), [&](CellIndex n) {
                any = any || claimed[static_cast<std::size_t>(n)];
            });
            return any;
        });
        if (!touches) out.push_back(std::move(group));
    }
    return out;
}

}  // namespace pickcell
