#pragma once
// What one pick cycle hands to the robot: picks in the robot frame, or an error.
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace pickcell {

struct RobotPick {
    int id = 0;        // unique within the cycle, 1-based, in pick order
    std::string part;  // part name of the matched template
    std::string template_id;
    double overlap_percent = 0.0;  // OF of the match
    double error_mm = 0.0;         // EF of the match
    Eigen::Isometry3d T_robot_part = Eigen::Isometry3d::Identity();
    std::vector<Eigen::Isometry3d> T_robot_grasps;  // grasp poses of the template, robot frame
};

struct CycleReport {
    bool ok = false;                      // starts pessimistic
    std::string error = "cycle not run";  // why not ok
    int cycle = 0;                        // cycle number since start
    std::string source;                   // camera address or replayed recording
    std::string calibration;              // which calibration produced the robot poses
    std::vector<RobotPick> picks;
    std::map<std::string, double> stage_ms;  // per-stage timings
};

}  // namespace pickcell
