#pragma once
// The calibration a cell runs with (issue #7): the sensor correction applied
// to every scan before segmentation, and T_robot_world applied to every pose.
// Both come from the calibration.yaml that cell.yaml references; without one,
// the sensor is nominal (Scan3d) and T_robot_world is cell.yaml's
// robot.T_robot_world (identity by default).
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "app/cell/pick_cycle.h"
#include "app/cell_config.h"
#include "calibration/sensor_calibration.h"
#include "core/range_map.h"

namespace pickcell {

struct CellCalibration {
    std::optional<SensorCalibration> sensor;  // nullopt: nominal Scan3d calibration
    Eigen::Isometry3d T_robot_world = Eigen::Isometry3d::Identity();
    std::string description = "uncalibrated (T_robot_world = identity)";  // stated with poses
};

// Throws ConfigError when cell.yaml's robot.T_robot_world is not rigid, or is
// set (not identity) while the calibration file has a robot section too;
// FileError naming the file when calibration.yaml is unreadable or invalid.
CellCalibration cellCalibration(const CellConfig& config);

// Puts the calibration `config` references into `models` (T_robot_world, its
// description, the sensor correction). Throws as cellCalibration does.
void addCalibration(CellModels& models, const CellConfig& config);

// The map with the sensor correction applied (itself when there is none).
// Throws Error when the correction does not fit the map (another ROI width).
RangeMap calibratedMap(const RangeMap& map, const std::optional<SensorCalibration>& sensor);
inline RangeMap calibratedMap(const RangeMap& map, const CellCalibration& calibration) {
    return calibratedMap(map, calibration.sensor);
}

}  // namespace pickcell
