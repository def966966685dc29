#include "segmentation/clustering.h"

#include <algorithm>

#include "core/scratch.h"
#include "segmentation/grid_bounds.h"
#include "segmentation/union_find.h"

namespace pickcell {

std::vector<int32_t>& componentLabels(const RangeMap& map, const CellIndices& cells,
                                      const ClusteringParams& params) {
    const int rows = map.rows(), cols = map.cols();
    // Map-sized working arrays, reused between calls (core/scratch.h).
    thread_local std::vector<uint8_t> member;
    thread_local std::vector<int32_t> parent, label, jump;
    cellMask(map, cells, &member);
    const GridBounds bounds = gridBounds(map, member);
    const float d = static_cast<float>(params.distance_mm);
    const float d2 = d * d;
    // Window radii: a cell of column c' with |c' - c| > rc(c) is >= d/sx away in x alone.
    std::vector<int> rc(cols), rr(rows);
    for (int c = 0; c < cols; ++c) rc[c] = bounds.x.radiusFor(c, d / params.scale_x);
    for (int r = 0; r < rows; ++r) rr[r] = bounds.y.radiusFor(r, d / params.scale_y);

    UnionFind uf(parent, map.size());
    auto close = [&](CellIndex a, CellIndex b) {
        return member[b] && clusterDistance2(map[a], map[b], params) < d2;
    };
    // Pass 1: the four forward 8-neighbours, which join almost every surface.
    for (CellIndex a : cells) {
        const int r = map.rowOf(a), c = map.colOf(a);
        if (c + 1 < cols && close(a, a + 1)) uf.unite(a, a + 1);
        if (r + 1 < rows) {
            const CellIndex b = a + cols;
            if (c > 0 && close(a, b - 1)) uf.unite(a, b - 1);
            if (close(a, b)) uf.unite(a, b);
            if (c + 1 < cols && close(a, b + 1)) uf.unite(a, b + 1);
        }
    }
    // Pass 2: the forward half of each window. A pair already in one set (by the
    // snapshot of pass 1, which only ever merges further) needs no distance test.
    // Pairs (a, b) with b before a are tested from b, whose window holds a.
    // jump[b] skips what needs no test: from a member cell, to the next member cell
    // of its row with another label, over the non-member cells between (the filter
    // leaves many gaps inside one surface); from a non-member cell, to the next
    // member cell. So a window row inside one surface costs one or two steps, not
    // its width, gaps or not. Union-find roots are each component's smallest cell
    // whatever the order of the unions, so the labels do not depend on it.
    scratch(label, map.size(), int32_t{-1});
    for (CellIndex a : cells) label[a] = uf.find(a);
    jump.resize(map.size());  // every cell is written below
    for (int r = 0; r < rows; ++r) {
        const CellIndex base = r * cols;
        CellIndex next_member = base + cols;  // first member cell after c (or row end)
        CellIndex next_other = base + cols;   // first member after next_member's run
        for (int c = cols - 1; c >= 0; --c) {
            const CellIndex b = base + c;
            if (label[b] < 0) {
                jump[b] = next_member;
                continue;
            }
            // next_member is b's successor among member cells: same label, same run.
            if (next_member == base + cols || label[next_member] != label[b]) {
                next_other = next_member;
            }
            jump[b] = next_other;
            next_member = b;
        }
    }
    for (CellIndex a : cells) {
        const int r = map.rowOf(a), c = map.colOf(a);
        const int32_t la = label[a];
        const int wr = rr[r], wc = rc[c];
        const int c0 = std::max(0, c - wc), c1 = std::min(cols - 1, c + wc);
        const int r1 = std::min(rows - 1, r + wr);
        for (int r2 = r; r2 <= r1; ++r2) {
            const CellIndex base = r2 * cols;
            const CellIndex end = base + c1;
            CellIndex b = base + (r2 == r ? c + 1 : c0);
            if (b <= end && label[b] < 0) b = jump[b];
            while (b <= end) {
                if (label[b] == la) {
                    b = jump[b];
                    continue;
                }
                if (clusterDistance2(map[a], map[b], params) < d2) uf.unite(a, b);
                ++b;
                if (b <= end && label[b] < 0) b = jump[b];
            }
        }
    }
    for (CellIndex a : cells) label[a] = uf.find(a);
    return label;
}

Clustering euclideanClusters(const RangeMap& map, const CellIndices& cells,
                             const ClusteringParams& params) {
    Clustering out;
    // Rewritten in place below (root slots): a copy of the map-sized labels
    // would cost the fresh pages core/scratch.h avoids.
    std::vector<int32_t>& label = componentLabels(map, cells, params);
    // Roots are each component's smallest cell, so visiting cells in row-major
    // order meets every root before the rest of its component; the root's label
    // slot then stores the component number, encoded as -(number + 2).
    CellIndices sorted;
    const CellIndices* order = &cells;
    if (!std::is_sorted(cells.begin(), cells.end())) {
        sorted = cells;
        std::sort(sorted.begin(), sorted.end());
        order = &sorted;
    }
    std::vector<CellIndices> components;
    for (CellIndex a : *order) {
        const int32_t root = label[a];
        if (root == a) {
            label[a] = -static_cast<int32_t>(components.size()) - 2;
            components.push_back({a});
        } else {
            components[-label[root] - 2].push_back(a);
        }
    }
    for (CellIndices& comp : components) {
        if (static_cast<int>(comp.size()) < params.min_points) {
            ++out.noise_clusters;
            out.noise_points += static_cast<int>(comp.size());
        } else {
            out.clusters.push_back(std::move(comp));
        }
    }
    out.ok = true;
    out.message = std::to_string(out.clusters.size()) + " clusters, " +
                  std::to_string(out.noise_clusters) + " noise components";
    return out;
}

}  // namespace pickcell
