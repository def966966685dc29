#pragma once
// calibration.yaml: what `pickcell calibrate sensor|robot` found, in one file
// (docs/formats.md). Each section is optional and carries its provenance, so
// every pose the cell emits can say which calibration produced it.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "calibration/sensor_calibration.h"

namespace pickcell {

struct Provenance {
    std::string created;           // ISO 8601 UTC
    std::string source;            // gauge recording / pairs file
    std::string pickcell_version;  // of the pickcell that fitted it
    double rms_mm = 0.0;           // fit residual, RMS
    double max_mm = 0.0;           // fit residual, largest
    int samples = 0;               // cells (sensor) or pairs (robot) of the fit
};

struct SensorCalibrationRecord {
    SensorCalibration calibration;
    std::string gauge;  // gauge file used
    Provenance provenance;
};

struct RobotCalibrationRecord {
    Eigen::Isometry3d T_robot_world = Eigen::Isometry3d::Identity();
    std::vector<double> residuals_mm;  // per pair
    Provenance provenance;
};

struct CalibrationFile {
    std::optional<SensorCalibrationRecord> sensor;
    std::optional<RobotCalibrationRecord> robot;

    // One line for reports: which calibration, from when, how good.
    std::string summary(const std::string& path) const;
};

// Atomic write. load throws FileError naming the file and the key on unknown
// keys, missing keys, wrong types and out-of-range values (a rotation that is
// not orthonormal, a scale far from 1).
void saveCalibrationFile(const CalibrationFile& file, const std::string& path);
CalibrationFile loadCalibrationFile(const std::string& path);

// Loads path if it exists, else an empty file: what `calibrate` merges into.
CalibrationFile loadOrEmptyCalibrationFile(const std::string& path);

// Checks that a 4x4 is a rigid transform (orthonormal R with det +1, last row
// 0 0 0 1) within tolerance; on failure error says how it is not.
bool isRigid(const Eigen::Matrix4d& T, std::string* error = nullptr);

}  // namespace pickcell
