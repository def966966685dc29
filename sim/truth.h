#pragma once
// Ground truth of a simulated scan: what evaluation compares against.
#include <string>
#include <vector>

#include "sim/parts.h"

namespace pickcell::sim {

// Per-cell labels: a part's index in Scene::parts, or one of these.
constexpr int kLabelPlate = -1;    // plate or bin wall
constexpr int kLabelMissing = -2;  // no data (shadow, occlusion, out of range)
constexpr int kLabelOutlier = -3;  // a spurious value that belongs to no surface

struct PartTruth {
    int id = -1;  // index in Scene::parts and value in the label map
    std::string name;
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();
    std::vector<Symmetry> symmetries;
    int visible_cells = 0;               // cells whose reported surface is this part
    int alone_cells = 0;                 // cells it would give alone on the plate, same sensor
    double visible_fraction = 0.0;       // visible / alone, 0 when alone_cells == 0
    std::vector<int> occludes;           // parts it lies over (ids)
    std::vector<int> occluded_by;        // parts that lie over it (ids)
    std::vector<int> occluded_by_cells;  // per occluded_by: cells where it lies over this part
    bool pickable = false;               // nothing lies over it and it is seen at all
};

struct GroundTruth {
    int rows = 0;
    int cols = 0;
    std::vector<int16_t> labels;  // rows * cols, row-major, like Recording::raw
    std::vector<PartTruth> parts;
    double y_origin_offset_mm = 0.0;  // recorded y = world y + this
    uint64_t seed = 0;

    int label(int row, int col) const { return labels[static_cast<std::size_t>(row) * cols + col]; }
};

// truth.yaml plus labels.png (16-bit, value = label + 3, so outlier 0,
// missing 1, plate 2, part i -> i + 3) in dir. Throws FileError.
void saveTruth(const GroundTruth& truth, const std::string& dir);
GroundTruth loadTruth(const std::string& dir);

}  // namespace pickcell::sim
