#include "app/cell/cell_calibration.h"

#include "calibration/calibration_file.h"
#include "core/error.h"

namespace pickcell {

CellCalibration cellCalibration(const CellConfig& config) {
    CellCalibration out;
    Eigen::Matrix4d T_cell;
    for (int i = 0; i < 16; ++i) T_cell(i / 4, i % 4) = config.robot.T_robot_world[i];
    std::string why;
    if (!isRigid(T_cell, &why)) throw ConfigError("'robot.T_robot_world' " + why);
    const bool cell_T = !T_cell.isIdentity(0.0);
    if (cell_T) {
        out.T_robot_world.matrix() = T_cell;
        out.description = "T_robot_world from cell.yaml robot.T_robot_world";
    }
    if (config.calibration.file.empty()) return out;

    const CalibrationFile file = loadCalibrationFile(config.calibration.file);
    if (file.sensor) out.sensor = file.sensor->calibration;
    if (file.robot) {
        if (cell_T) {
            throw ConfigError("'robot.T_robot_world' is set in cell.yaml and " +
                              config.calibration.file +
                              " has a robot calibration too: keep one of them");
        }
        out.T_robot_world = file.robot->T_robot_world;
    }
    out.description = file.summary(config.calibration.file);
    if (cell_T) out.description += "; T_robot_world from cell.yaml";
    return out;
}

void addCalibration(CellModels& models, const CellConfig& config) {
    const CellCalibration calibration = cellCalibration(config);
    models.T_robot_world = calibration.T_robot_world;
    models.calibration = calibration.description;
    models.sensor = calibration.sensor;
}

RangeMap calibratedMap(const RangeMap& map, const std::optional<SensorCalibration>& sensor) {
    if (!sensor) return map;
    CalibratedMap c = calibrateMap(map, *sensor);
    if (!c.ok) throw Error("sensor calibration: " + c.message);
    return std::move(c.map);
}

}  // namespace pickcell
