#pragma once
// Robot calibration: T_robot_world from point pairs (issue #7).
//
// The scanner is fixed and the robot stands beside it. The integrator marks
// points that are visible in a scan (world frame, mm) and touches each with
// the robot's TCP (robot base frame, mm). The rigid transform that maps one
// set onto the other,
//
//   T_robot_world = argmin_{R, t} sum_i || R p_world_i + t - p_robot_i ||^2,
//
// has a closed form (Umeyama 1991, Eigen::umeyama without scale); a Ceres
// refinement with a robust loss then lowers the weight of one badly touched
// pair. Every pair's residual and the RMS are reported.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/params.h"

namespace pickcell {

struct PointPair {
    Eigen::Vector3d p_world;  // the mark measured in a scan, mm
    Eigen::Vector3d p_robot;  // the TCP touching it, robot base frame, mm
};

struct RobotCalibrationParams {
    int min_pairs = 4;               // three are enough in theory; four show an error
    double min_separation_mm = 1.0;  // two marks closer than this are one mark
    double min_spread_mm = 5.0;      // RMS distance of the marks from their best-fit line
    double max_residual_mm = 2.0;    // a pair off by more than this refuses the fit
    double huber_mm = 0.0;           // Ceres refinement loss scale; 0 = plain least squares

    template <class V>
    void visit(V& v) {
        v.number("min_pairs", min_pairs, "point pairs a fit needs", 3, 100000, "pairs");
        v.number("min_separation_mm", min_separation_mm, "closest two marks may be", 1e-6, 1e4,
                 "mm");
        v.number("min_spread_mm", min_spread_mm, "RMS distance of the marks from their line", 1e-6,
                 1e4, "mm");
        v.number("max_residual_mm", max_residual_mm, "largest residual of an accepted fit", 1e-6,
                 1e4, "mm");
        v.number("huber_mm", huber_mm, "robust loss scale, 0 = off", 0.0, 1e4, "mm");
    }
};

struct RobotCalibrationResult {
    bool ok = false;
    std::string message = "fitRobotCalibration was not called";
    Eigen::Isometry3d T_robot_world = Eigen::Isometry3d::Identity();
    std::vector<double> residuals_mm;  // || T p_world_i - p_robot_i ||, per pair
    double rms_mm = 0.0;
    double max_mm = 0.0;
    int worst_pair = -1;  // index of the pair with the largest residual
};

// Refuses (ok = false, message) fewer than min_pairs pairs, coincident marks,
// collinear marks (a rotation about their line is free) and a fit with a
// residual above max_residual_mm; the transform and residuals are still
// filled in the last case so the integrator sees which pair is off.
RobotCalibrationResult fitRobotCalibration(const std::vector<PointPair>& pairs,
                                           const RobotCalibrationParams& params);

// pairs.csv: one pair per line "world_x,world_y,world_z,robot_x,robot_y,robot_z"
// (mm); '#' comments, blank lines and one header line of names are skipped.
// Throws FileError naming the file and the line.
std::vector<PointPair> loadPointPairs(const std::string& path);

}  // namespace pickcell
