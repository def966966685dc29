#pragma once
// cell.yaml: one section per stage, each mirroring that stage's Params struct.
// Defaults live in the structs only; this loader fills what the file sets.
#include <string>

#include "acquisition/acquisition_params.h"
#include "app/cell_params.h"
#include "matching/matching_params.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct CellConfig {
    AcquisitionParams acquisition;
    PlateParams plate;
    FilterParams filter;
    ClusteringParams clustering;
    SelectionParams selection;
    RestorationParams restoration;
    ConvexityParams convexity;
    MatchingParams matching;
    RobotParams robot;
    CalibrationParams calibration;
    OutputParams outputs;

    // Calls f(section name, params) for every section, in file order.
    template <class F>
    void forEachSection(F&& f) {
        f("acquisition", acquisition);
        f("plate", plate);
        f("filter", filter);
        f("clustering", clustering);
        f("selection", selection);
        f("restoration", restoration);
        f("convexity", convexity);
        f("matching", matching);
        f("robot", robot);
        f("calibration", calibration);
        f("outputs", outputs);
    }
};

// Parses YAML text. Throws ConfigError naming the key, the value and the
// allowed range on an unknown section or key, a wrong type or an out-of-range
// value. `source` names the file in messages.
CellConfig parseCellConfig(const std::string& yaml_text, const std::string& source);
// Also resolves a relative calibration.file against the folder of path.
CellConfig loadCellConfig(const std::string& path);

// The complete default file, every key commented with its meaning and range.
std::string defaultCellConfigYaml();

}  // namespace pickcell
