#pragma once
// Scoring one pick cycle against the simulator's ground truth, and summing
// scenes into the figures `pickcell eval` reports (docs/evaluation.md defines
// every metric). Pure functions of (cycle outcome, truth): the harness itself
// is tested on hand-built outcomes.
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "app/cell/pick_cycle.h"
#include "app/cell/truth_check.h"
#include "sim/truth.h"

namespace pickcell {

struct EvaluationParams {
    PickTolerance tolerance;  // a pick further off or turned more than this is false
    // A part is "found" when one selected cluster holds most of it: at least
    // this share of the part's labelled cells that any cluster holds.
    double found_share = 0.8;
    // A cluster is under-segmented when a second part holds at least this share
    // of its labelled part cells.
    double merged_share = 0.1;
};

// One pick of a cycle against the truth of the part its cluster mostly shows.
struct JudgedPick {
    int pick_id = 0;
    std::string picked_as;
    std::string truth = "(none)";  // "(none)" when most of the cluster is no part
    bool pickable = false;         // of the true part
    int covered_cells = 0;         // of the true part under other parts (truth)
    bool has_error = false;        // the part is right, so a pose error is defined
    double error_mm = 0.0, error_deg = 0.0;
    std::string false_reason;  // empty for a good pick, else PickCheck::reason
};

std::vector<JudgedPick> judgePicks(const CycleOutcome& outcome, const sim::GroundTruth& truth,
                                   const EvaluationParams& params);

// The parts of one way of lying: on the plate, or on other parts (the part
// lies over another somewhere: sim::PartTruth::occludes).
struct RestGroup {
    int pickable = 0;    // pickable parts
    int found = 0;       // ... found as exactly one selected cluster
    int selected = 0;    // selected clusters whose (majority) part lies this way
    int identified = 0;  // ... matched as their true part
};

struct SceneScore {
    uint64_t seed = 0;
    bool cycle_ok = false;
    std::string message;
    int parts = 0;              // parts in the scene
    int pickable_parts = 0;     // nothing lies over them and they are seen
    int selected_clusters = 0;  // clusters segmentation kept, and the reviewed ones
    int pickable_found = 0;     // pickable parts that are exactly one selected cluster
    int over_segmented = 0;     // parts split over two or more clusters
    int under_segmented = 0;    // selected clusters holding two or more parts
    int joined_fragments = 0;   // clusters the matcher joined to another (one part)
    int reviewed = 0;           // selected clusters the matcher added (review_occluded)
    int covered_selected = 0;   // selected clusters whose part is covered
    int identified = 0;         // selected clusters matched as their true part
    int misidentified = 0;      // ... matched as another part, or matched while no part
    int unassigned = 0;         // ... left without a match
    int picks = 0;
    std::vector<JudgedPick> false_picks;
    // The first pick (the robot's next part; a cell that picks one part per
    // scan takes only this one): right, false, or neither when there is none.
    bool first_pick_right = false, first_pick_false = false;
    RestGroup on_plate, on_parts;       // the figures above split by how the part lies
    std::vector<uint8_t> found;         // per part: pickable and found (pickable_found counts them)
    std::vector<double> pose_error_mm;  // per pick of a correctly identified cluster
    std::vector<double> pose_error_deg;  // (symmetry-aware)
    std::map<std::string, double> stage_ms;
    double cycle_ms = 0.0;
};

SceneScore scoreCycle(const CycleOutcome& outcome, const sim::GroundTruth& truth,
                      const EvaluationParams& params);

struct Spread {
    double median = 0.0, p95 = 0.0, max = 0.0;
};
// Median, 95th percentile (nearest rank) and maximum; zeros when empty.
Spread spread(std::vector<double> values);

// The figures over all scenes; the JSON keys of docs/evaluation.md.
nlohmann::json summaryJson(const std::vector<SceneScore>& scenes);
// The same for the terminal.
std::string summaryTable(const std::vector<SceneScore>& scenes);

}  // namespace pickcell
