#pragma once
// The disparity map DM of an aligned template-cluster pair and its two
// figures of merit, exactly as method.md §4 defines them.
//
// DM is a W x H grid (the scene's cells) over the union footprint of the
// aligned template and the cluster. Per cell: dz = z_template - z_cluster where
// both have data; "Inf" where only one has; "NaN" where neither has. Beyond
// the paper: where the cluster has no cell but the scene has a surface within
// ClusterView::join_tolerance_mm of the template, that surface counts as the
// cluster's (a part that segmentation split at a step is still one part).
//     OF = 100 * (1 - N_Inf / (W * H - N_NaN))   %                  (3)
//     EF = sqrt( sum dz^2 / N_A )                mm, N_A = cells with dz   (4)
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "matching/cluster_view.h"

namespace pickcell {

struct DisparityMap {
    enum class Cell : uint8_t {
        kBoth,          // dz valid
        kTemplateOnly,  // "Inf": the template has data, the cluster none
        kClusterOnly,   // "Inf": the cluster has data, the template none
        kNeither,       // "NaN"
    };
    int row0 = 0, col0 = 0;  // scene cell of DM(0, 0)
    int rows = 0, cols = 0;  // H, W
    std::vector<float> dz;   // rows * cols, mm; NaN unless kBoth
    std::vector<Cell> cells;
    int n_valid = 0, n_inf = 0, n_nan = 0;                      // N_A, N_Inf, N_NaN
    double overlap_percent = 0.0;                               // OF (3)
    double error_mm = std::numeric_limits<double>::infinity();  // EF (4)
    bool ok = false;
    std::string message = "computeDisparity was not called";
};

// template_points in the template frame; T_world_part maps them into the scene.
// A template cell is the template point nearest the sensor among those
// projecting into it; a cell farther from the sensor than most of its 8
// neighbours by more than ClusterView::hidden_step_mm holds a point the
// template's own top hides and is emptied (then, beside emptied cells, one
// farther than half of them, for a few rounds); an empty cell with >= 4 of its 8
// neighbours filled takes their mean (the rotated template grid leaves
// holes that are sampling, not missing surface).
DisparityMap computeDisparity(const std::vector<Eigen::Vector3f>& template_points,
                              const Eigen::Isometry3d& T_world_part, const ClusterView& cluster);

// Colour image like the paper's Fig. 10: dz on a blue-green-red scale over
// [-range, +range] (range_mm <= 0: max |dz|), template-only cells light grey,
// cluster-only cells dark grey, NaN black, a scale bar with labels on the right.
cv::Mat disparityImage(const DisparityMap& dm, double range_mm = 0.0);
// Writes disparityImage() as PNG; throws FileError if it cannot be written.
void writeDisparityPng(const DisparityMap& dm, const std::string& path, double range_mm = 0.0);

}  // namespace pickcell
