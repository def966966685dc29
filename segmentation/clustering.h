#pragma once
// Euclidean clustering, RBNN / g-RBNN (method.md §3.2, paper §4.2).
//
// Clusters are the connected components of the graph joining two points when
// D(p, q) = sqrt((sx Δx)² + (sy Δy)² + (sz Δz)²) < d_ThE: exactly single
// linkage cut at d_ThE, so two clusters satisfy min D >= d_ThE (paper eq. 1).
// Components with fewer than min_points points are noise.
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct Clustering {
    bool ok = false;
    std::string message = "euclideanClusters was not called";
    // Each cluster's cells in row-major order; clusters ordered by their first cell.
    std::vector<CellIndices> clusters;
    int noise_clusters = 0;  // components below min_points
    int noise_points = 0;
};

// On the grid: every cell's window is sized so that all cells within d_ThE lie in
// it (grid_bounds.h); pairs are joined with union-find, so cost is linear in the
// points for a bounded window. The working arrays are indexed by member cell, so
// no pass runs over the whole map. `cells` need not be sorted (a copy is then).
Clustering euclideanClusters(const RangeMap& map, const CellIndices& cells,
                             const ClusteringParams& params);

// The g-RBNN scales as floats, converted once: a loop over many pairs then
// does not convert them per pair.
struct ClusterScales {
    float x, y, z;
    explicit ClusterScales(const ClusteringParams& p)
        : x(static_cast<float>(p.scale_x)),
          y(static_cast<float>(p.scale_y)),
          z(static_cast<float>(p.scale_z)) {}
    // g-RBNN distance² between two points.
    float distance2(const Point3f& a, const Point3f& b) const {
        const float dx = x * (a.x - b.x);
        const float dy = y * (a.y - b.y);
        const float dz = z * (a.z - b.z);
        return dx * dx + dy * dy + dz * dz;
    }
};

// g-RBNN distance² between two points.
inline float clusterDistance2(const Point3f& a, const Point3f& b, const ClusteringParams& p) {
    return ClusterScales(p).distance2(a, b);
}

// Connected components of `cells` under the clustering distance as union-find
// roots, for reuse by other stages: label[i] = root of cell i, -1 for non-members.
// The array is this thread's scratch buffer (core/scratch.h): the caller may
// change it; the thread's next call rewrites it.
std::vector<int32_t>& componentLabels(const RangeMap& map, const CellIndices& cells,
                                      const ClusteringParams& params);

}  // namespace pickcell
