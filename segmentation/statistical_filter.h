#pragma once
// Statistical filter of sparse points (method.md §3.1, paper §4.1).
//
// d_mean(q) = (1/n) Σ_{i=1..n} ‖q - p_i‖ over the n nearest other points p_i
// of the set (exact, ties irrelevant to the mean). The d_mean histogram gives
// μ (its peak, or the lowest d_mean as in the paper) and σ = q - μ where q is
// the d_mean at which the cumulative area reaches 68.27 %; points with
// d_mean <= d_ThF = μ + α·σ are kept.
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct NeighbourDistances {
    bool ok = false;
    std::string message = "meanNeighbourDistances was not called";
    // d_mean per input cell, same order; +inf for an isolated point (fewer than
    // n other points within max_search_mm).
    std::vector<float> d_mean;
    int isolated = 0;
    long long candidates = 0;  // distances evaluated (cost measure)
    int lanes = 0;             // float lanes per vector of the search that ran (4 or 8)
};

// Exact k-NN on the grid: candidates come from a window around the cell that is
// widened until the k-th distance found is <= the lower bound for every cell
// outside it (grid_bounds.h), or the bound exceeds max_search_mm. On `threads`
// workers (0 = all cores); the result does not depend on their number, nor on
// `lanes`: 0 = the widest vectors this CPU has (8 with AVX2, else 4), 4 = the
// SSE baseline (lanes.h).
NeighbourDistances meanNeighbourDistances(const RangeMap& map, const CellIndices& cells,
                                          int neighbours, double max_search_mm, int threads = 1,
                                          int lanes = 0);

// The lanes meanNeighbourDistances uses when asked for `requested` (0 or 4).
int neighbourSearchLanes(int requested = 0);

struct DistanceStats {
    bool ok = false;
    std::string message = "distanceStats was not called";
    double min = 0.0, max = 0.0;  // finite d_mean range, mm
    double bin_width = 0.0;       // mm
    double mu = 0.0;              // mm
    double q6827 = 0.0;           // d_mean at 68.27 % of the histogram area, mm
    double sigma = 0.0;           // max(0, q6827 - mu), mm
    double threshold = 0.0;       // d_ThF = mu + alpha * sigma, mm
    std::vector<int> histogram;   // bins over [min, max]
};

// Histogram statistics of the finite values of d_mean.
DistanceStats distanceStats(const std::vector<float>& d_mean, const FilterParams& params);

struct FilterResult {
    bool ok = false;
    std::string message = "statisticalFilter was not called";
    CellIndices kept;  // row-major
    int removed = 0;
    int isolated = 0;
    DistanceStats stats;
};

// Keeps the cells with d_mean <= d_ThF; disabled, it keeps every cell.
FilterResult statisticalFilter(const RangeMap& map, const CellIndices& cells,
                               const FilterParams& params);

}  // namespace pickcell
