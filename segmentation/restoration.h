#pragma once
// Cluster restoration (method.md §3.4, paper §4.4).
//
// Filtering erodes clusters; restoration gives each cluster back the plate-free,
// unfiltered cells of its region without taking cells of a neighbour. Rule:
// step 0 owns every cell of every cluster (selected or not, so occluded
// neighbours keep theirs). At step t = 1..max_steps, each object cell u owned
// by nobody, that has owned grid 8-neighbours v with D(u, v) < d_ThE (the
// clustering distance), joins the owner of the nearest such v (smallest D, then
// smallest cluster number); all joins of a step happen at once, so the result
// does not depend on the visiting order. It stops at the first step without
// joins. So a cell is regained by the cluster that reaches it first along a
// chain of adjacent object cells each closer than d_ThE, one ring per step: the
// grid chain, rather than any pair within d_ThE, keeps the cost linear.
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct Restoration {
    bool ok = false;
    std::string message = "restoreClusters was not called";
    std::vector<CellIndices> clusters;  // per input cluster, row-major
    int regained = 0;                   // object cells given to a cluster
    int unclaimed = 0;                  // object cells left with no cluster
    int steps = 0;                      // steps that assigned cells
};

// object_cells: every plate-free cell (a superset of the clusters' cells).
// Disabled, the clusters are returned unchanged.
Restoration restoreClusters(const RangeMap& map, const CellIndices& object_cells,
                            const std::vector<CellIndices>& clusters,
                            const ClusteringParams& metric, const RestorationParams& params);

// The object cells in none of the restored clusters, as clusters of their
// own under the clustering rule (euclideanClusters: d_ThE, min_points),
// only the groups that touch no restored cluster (8-neighbours); the rest
// stay unclaimed (transition points, specks, faces restoration missed).
std::vector<CellIndices> unclaimedClusters(const RangeMap& map, const CellIndices& object_cells,
                                           const std::vector<CellIndices>& restored,
                                           const ClusteringParams& metric);

}  // namespace pickcell
