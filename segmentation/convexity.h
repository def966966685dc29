#pragma once
// Split of clusters by local convexity (seed 002, method.md §6), beyond the paper.
//
// Each cell gets a normal n from central differences over normal_step cells along
// the row and the column (within its cluster), oriented up. Two 4-neighbours a, b
// of one cluster with D(a, b) < d_ThE stay joined unless the edge is concave:
// (n_b - n_a)·(p_b - p_a) < 0 (the normals converge, as across the valley between
// two touching parts) and the angle between n_a and n_b exceeds max_angle_deg. The
// pieces are the connected components of the joined edges; pieces with fewer
// than clustering.min_points cells are dropped (restoration can give them back).
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct ConvexSplit {
    bool ok = false;
    std::string message = "splitByConvexity was not called";
    std::vector<CellIndices> clusters;  // row-major cells, ordered by first cell
    int cut_edges = 0;                  // concave edges removed
    int dropped_points = 0;             // cells of pieces below min_points
};

// Disabled, the clusters are returned unchanged.
ConvexSplit splitByConvexity(const RangeMap& map, const std::vector<CellIndices>& clusters,
                             const ClusteringParams& metric, const ConvexityParams& params);

}  // namespace pickcell
