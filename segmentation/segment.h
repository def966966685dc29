#pragma once
// The whole segmentation block (method.md §2-3): plate subtraction, statistical
// filter, Euclidean clustering, optional convexity split, restoration, occlusion
// selection on the restored clusters (segment.cpp says why restoration comes first).
#include <string>
#include <vector>

#include "core/range_map.h"
#include "segmentation/plate.h"
#include "segmentation/segmentation_params.h"
#include "segmentation/selection.h"
#include "segmentation/statistical_filter.h"

namespace pickcell {

struct SegmentationParams {
    PlateParams plate;
    FilterParams filter;
    ClusteringParams clustering;
    SelectionParams selection;
    RestorationParams restoration;
    ConvexityParams convexity;  // after clustering, before restoration; off by default
};

// The first invalid field of any stage, named with its section.
bool isValid(const SegmentationParams& params, std::string* error = nullptr);

struct SegmentedCluster {
    CellIndices cells;             // restored cells (plate-free, unfiltered), row-major
    CellIndices filtered_cells;    // the cluster as extracted from the filtered cloud
    CellBox box;                   // of `cells`
    double mean_z_mm = 0.0;        // of `cells`
    bool selected = false;         // not occluded by any other cluster
    std::vector<int> occluded_by;  // clusters above this one
    std::vector<int> occludes;     // clusters below this one
    // Clusters under this one and under nothing else: pieces of the
    // same part (a standing arm's top edge over its base, a knob's head over
    // its foot: the part's own step splits it) or parts this one lies on. The
    // matcher tells them apart (matching/match.h, fragments).
    std::vector<int> fragments;
    // The cluster this one was matched together with as one part (set by the
    // pick cycle when the matcher joined the fragments; its cells are then in
    // that cluster's cells too), -1 if none.
    int joined_into = -1;
    // Selected by the pick cycle although segmentation judged it occluded:
    // the matcher found the identified part in the clear (matching/match.h,
    // review_occluded).
    bool reviewed = false;
};

struct StageTimings {  // wall-clock ms
    double plate = 0, filter = 0, clustering = 0, convexity = 0, selection = 0, restoration = 0,
           total = 0;
};

struct SegmentationCounts {
    int valid_cells = 0, plate_cells = 0, object_cells = 0;
    int filtered_out = 0, isolated = 0;
    int clusters = 0, noise_clusters = 0, noise_points = 0;
    int convexity_cuts = 0;  // concave edges cut (convexity split enabled)
    int selected = 0, occluded = 0;
    int regained = 0, unclaimed = 0;
    int unclaimed_clusters = 0;  // clusters made of unclaimed cells (cluster_unclaimed)
};

struct SegmentationResult {
    bool ok = false;
    std::string message = "segment was not called";
    std::vector<SegmentedCluster> clusters;  // ordered by first filtered cell
    std::vector<Occlusion> occlusions;
    DistanceStats filter_stats;
    SegmentationCounts counts;
    StageTimings ms;
};

// ok is false for invalid params or when a stage fails; an empty plate (no
// object cells) or no cluster is a valid outcome (ok, no clusters, a message).
SegmentationResult segment(const RangeMap& scan, const PlateModel& plate,
                           const SegmentationParams& params);

}  // namespace pickcell
