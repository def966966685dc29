// `pickcell calibrate plate|sensor|robot`: the cell's calibration.
//   plate   the plate model from an empty-plate scan (plate.yaml)
//   sensor  range scale/offset, tilt and column table from a step-gauge scan
//   robot   T_robot_world from point pairs
// sensor and robot merge their section into calibration.yaml, keeping the other.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "app/cell/cell_calibration.h"
#include "app/cell_config.h"
#include "app/commands/command.h"
#include "calibration/calibration_file.h"
#include "calibration/robot_calibration.h"
#include "core/clock.h"
#include "core/cloud_io.h"
#include "core/version.h"
#include "segmentation/plate.h"

namespace pickcell {
namespace {

struct CalibrateOptions {
    std::string scan, out = "plate.yaml", config, gauge, pairs,
                      calibration_out = "calibration.yaml";
    bool no_column_table = false;
    double max_residual_mm = RobotCalibrationParams{}.max_residual_mm;
    double huber_mm = RobotCalibrationParams{}.huber_mm;
};

Provenance provenance(const std::string& source, double rms, double max, int samples) {
    return {utcNowIso8601(), source, kVersion, rms, max, samples};
}

int plate(const CalibrateOptions& o) {
    const CellConfig config = o.config.empty() ? CellConfig{} : loadCellConfig(o.config);
    // The plate is fitted in the frame the cycle sees: after the sensor correction.
    const RangeMap map = calibratedMap(loadRangeMap(o.scan), cellCalibration(config));
    const PlateFit fit = fitPlate(map, config.plate);
    if (!fit.ok) {
        spdlog::error("calibrate plate: {}", fit.message);
        return kExitFailure;
    }
    savePlateModel(fit.model, o.out);
    const PlateModel& m = fit.model;
    std::cout << "plate (" << m.method << "): normal (" << m.normal[0] << ", " << m.normal[1]
              << ", " << m.normal[2] << "), offset " << m.offset_mm << " mm, z_max " << m.z_max_mm
              << " mm, rms " << m.rms_mm << " mm over " << m.inliers << " of " << m.valid_cells
              << " cells -> " << o.out << "\n";
    return kExitOk;
}

int sensor(const CalibrateOptions& o) {
    SensorCalibrationParams params;
    params.column_table = !o.no_column_table;
    // Always from the nominal (Scan3d) map: the fit replaces any earlier correction.
    const SensorCalibrationResult fit =
        fitSensorCalibration(loadRangeMap(o.scan), loadStepGauge(o.gauge), params);
    if (!fit.ok) {
        spdlog::error("calibrate sensor: {}", fit.message);
        return kExitFailure;
    }
    CalibrationFile file = loadOrEmptyCalibrationFile(o.calibration_out);
    file.sensor = SensorCalibrationRecord{
        fit.calibration, o.gauge, provenance(o.scan, fit.rms_mm, fit.max_abs_mm, fit.used_cells)};
    saveCalibrationFile(file, o.calibration_out);
    std::cout << "sensor: " << fit.message << " -> " << o.calibration_out
              << "\n(fit the plate again with this calibration: calibrate plate --config a "
                 "cell.yaml whose calibration.file is "
              << o.calibration_out << ")\n";
    return kExitOk;
}

int robot(const CalibrateOptions& o) {
    RobotCalibrationParams params;
    params.max_residual_mm = o.max_residual_mm;
    params.huber_mm = o.huber_mm;
    const std::vector<PointPair> pairs = loadPointPairs(o.pairs);
    const RobotCalibrationResult fit = fitRobotCalibration(pairs, params);
    if (!fit.residuals_mm.empty()) {
        std::printf("%4s  %28s  %28s  %11s\n", "pair", "world (mm)", "robot (mm)", "residual mm");
        for (std::size_t i = 0; i < pairs.size(); ++i) {
            const Eigen::Vector3d& w = pairs[i].p_world;
            const Eigen::Vector3d& r = pairs[i].p_robot;
            std::printf("%4zu  %9.3f %9.3f %8.3f  %9.3f %9.3f %8.3f  %11.4f\n", i + 1, w.x(), w.y(),
                        w.z(), r.x(), r.y(), r.z(), fit.residuals_mm[i]);
        }
    }
    if (!fit.ok) {
        spdlog::error("calibrate robot: {}", fit.message);
        return kExitFailure;
    }
    CalibrationFile file = loadOrEmptyCalibrationFile(o.calibration_out);
    file.robot = RobotCalibrationRecord{
        fit.T_robot_world, fit.residuals_mm,
        provenance(o.pairs, fit.rms_mm, fit.max_mm, static_cast<int>(pairs.size()))};
    saveCalibrationFile(file, o.calibration_out);
    std::cout << "robot: " << fit.message << " -> " << o.calibration_out << "\nT_robot_world\n"
              << fit.T_robot_world.matrix() << "\n";
    return kExitOk;
}

}  // namespace

Command addCalibrateCommand(CLI::App& app) {
    auto opt = std::make_shared<CalibrateOptions>();
    Command cmd;
    cmd.parser = app.add_subcommand("calibrate", "Calibrate the cell: plate, sensor, robot");
    cmd.parser->require_subcommand(1);
    CLI::App* plate_cmd =
        cmd.parser->add_subcommand("plate", "Fit the plate model to an empty-plate scan");
    plate_cmd->add_option("--scan", opt->scan, "Recording (or PCD / SICK JSON) of the empty plate")
        ->required();
    plate_cmd->add_option("--out", opt->out, "Plate model file to write")->capture_default_str();
    plate_cmd
        ->add_option("--config", opt->config, "cell.yaml (its plate section and calibration.file)")
        ->check(CLI::ExistingFile);

    CLI::App* sensor_cmd = cmd.parser->add_subcommand(
        "sensor", "Range scale/offset, tilt and column table from a step-gauge scan");
    sensor_cmd->add_option("--scan", opt->scan, "Recording of the step gauge on the plate")
        ->required();
    sensor_cmd->add_option("--gauge", opt->gauge, "gauge.yaml: the steps' heights and widths")
        ->required()
        ->check(CLI::ExistingFile);
    sensor_cmd->add_option("--out", opt->calibration_out, "calibration.yaml to write or merge into")
        ->capture_default_str();
    sensor_cmd->add_flag("--no-column-table", opt->no_column_table,
                         "Fit scale, offset and tilt only, no per-column correction");

    CLI::App* robot_cmd =
        cmd.parser->add_subcommand("robot", "T_robot_world from >= 4 world/robot point pairs");
    robot_cmd
        ->add_option("--pairs", opt->pairs,
                     "CSV: world_x,world_y,world_z,robot_x,robot_y,robot_z per line (mm)")
        ->required()
        ->check(CLI::ExistingFile);
    robot_cmd->add_option("--out", opt->calibration_out, "calibration.yaml to write or merge into")
        ->capture_default_str();
    robot_cmd->add_option("--max-residual", opt->max_residual_mm, "Refuse a pair off by more, mm")
        ->capture_default_str();
    robot_cmd
        ->add_option("--huber", opt->huber_mm, "Robust loss scale of the refinement, mm; 0 = off")
        ->capture_default_str();

    cmd.run = [=]() -> int {
        if (plate_cmd->parsed()) return plate(*opt);
        if (sensor_cmd->parsed()) return sensor(*opt);
        if (robot_cmd->parsed()) return robot(*opt);
        return kExitUsage;
    };
    return cmd;
}

}  // namespace pickcell
