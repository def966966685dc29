#pragma once
// Cluster selection by occlusion (method.md §3.3, paper §4.3).
//
// For clusters i, j with bounding boxes B_i, B_j in (row, col): the boxes
// overlap iff their row intervals and their column intervals both intersect
// (this single test covers the paper's sixteen cases of Table 1). In the
// overlap O = B_i ∩ B_j, grown by overlap_margin cells on every side, z̄_i and
// z̄_j are the mean z of each cluster's own points inside O. (With margin 0, the
// paper's rule, a rectangular part lying wholly inside another's box is never
// compared: O is its own box and holds none of the lower part's points.) If both
// have >= min_overlap_points there, the lower mean is
// occluded by the higher, provided z̄ differs by more than min_height_mm (the
// paper uses 0; a few hundredths of a mm of noise then decide between two parts
// lying side by side). Otherwise (points of at most one in O) both stay.
// Beyond the paper, only clusters that touch are compared (touchingPairs):
// rotated parts apart on the plate have overlapping boxes too, and the paper's
// rule then removes the lower one although nothing lies on it.
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct Occlusion {
    int upper = -1;   // cluster on top
    int lower = -1;   // cluster it occludes
    CellBox overlap;  // the compared region (box overlap grown by the margin)
    int upper_points = 0, lower_points = 0;  // points of each inside the overlap
    double upper_mean_z = 0.0, lower_mean_z = 0.0;
};

struct Selection {
    bool ok = false;
    std::string message = "selectClusters was not called";
    std::vector<uint8_t> selected;              // per cluster: 1 unless occluded
    std::vector<std::vector<int>> occluded_by;  // per cluster: the clusters above it
    std::vector<Occlusion> occlusions;          // every pair compared with a winner
    int compared_pairs = 0;                     // overlapping boxes, both with points in O
};

// Pairs (i < j) of clusters that touch on the grid: a cell of one is a
// 4-neighbour of a cell of the other, or a 4-connected path of at most
// max_gap_cells bridge cells joins them. Bridge cells are the cells without data and, when
// object_cells is given, the object cells no cluster holds; plate cells and
// other clusters' cells never bridge. A part lying on another touches it
// (directly, or across the shadow it casts on it); two parts apart on the
// plate do not, whatever their bounding boxes do.
// grow (per cluster, optional): only these clusters' fronts grow (the others
// still stop fronts), so a pair of two non-growing clusters is never reported.
// selectClusters grows the clusters whose box meets another's, the only ones
// it compares.
std::vector<std::pair<int, int>> touchingPairs(const RangeMap& map,
                                               const std::vector<CellIndices>& clusters,
                                               const CellIndices* object_cells, int max_gap_cells,
                                               const std::vector<uint8_t>* grow = nullptr);

// Disabled, every cluster is selected and no relation is computed.
// object_cells (the plate subtraction's) lets unclustered object cells bridge
// a contact (SelectionParams::max_contact_gap_cells); without it only cells
// without data do.
Selection selectClusters(const RangeMap& map, const std::vector<CellIndices>& clusters,
                         const SelectionParams& params, const CellIndices* object_cells = nullptr);

}  // namespace pickcell
