#pragma once
// One pick cycle on a range map (method.md §2-4): segment, match every
// template to every selected cluster, rank, and express the picks in the
// robot frame. Acquisition happens before (camera or replay); this is the
// stateless part, shared by `cycle`, `serve`, `replay`, `demo` and `eval`.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "app/cell_config.h"
#include "app/server/cycle_report.h"
#include "calibration/sensor_calibration.h"
#include "matching/match.h"
#include "segmentation/segment.h"
#include "templates/template_db.h"

namespace pickcell {

// What the cell knows before the first scan.
struct CellModels {
    PlateModel plate;
    std::vector<Template> templates;
    // Per template: its model frame in the template frame (identity for taught
    // scans), so picks report the part's model pose (TemplateEntry).
    std::vector<Eigen::Isometry3d> T_template_model;
    Eigen::Isometry3d T_robot_world = Eigen::Isometry3d::Identity();
    std::string calibration = "uncalibrated (T_robot_world = identity)";
    // The sensor correction every scan gets before segmentation (calibratedMap);
    // nullopt: the camera's nominal Scan3d calibration.
    std::optional<SensorCalibration> sensor;
};

struct CycleOutcome {
    bool ok = false;
    std::string message = "runPickCycle was not called";
    SegmentationResult segmentation;
    MatchResult matching;       // matching.clusters[m] is segmentation cluster selected[m]
    std::vector<int> selected;  // indices of the selected segmentation clusters
    // The segmentation cluster of each unselected one given to the matcher
    // (UnselectedClusters::cells order; MatchResult::review_outcomes too).
    std::vector<int> unselected;
    std::vector<Eigen::Isometry3d> T_world_model;  // per pick: the part's model pose
    CycleReport report;                            // picks in the robot frame, timings
};

SegmentationParams segmentationParams(const CellConfig& config);

// Models from a template database (templates and their model poses).
CellModels modelsFrom(const TemplateDatabase& db, const PlateModel& plate);

// Never invents a pose: a cluster that is occluded or unassigned gives no pick.
CycleOutcome runPickCycle(const RangeMap& map, const CellModels& models, const CellConfig& config,
                          const std::string& source);

// result.json (deterministic: no timings), timings.json (per-stage wall-clock
// ms), overlay.png, clusters.ply and disparity maps, as config.outputs asks.
// Throws FileError naming the file that cannot be written.
void writeCycleOutputs(const CycleOutcome& outcome, const RangeMap& map,
                       const OutputParams& outputs, const std::string& dir);

// The pick table for the terminal.
std::string pickTable(const CycleOutcome& outcome);

}  // namespace pickcell
