#pragma once
// Recording: what `pickcell scan` writes and `pickcell replay` reads.
//
// A recording is a folder with two files (docs/formats.md):
//   recording.yaml  sidecar: camera identity, scan settings, sensor->world
//                   mapping, per-row y/timestamp/encoder, checksum of the raw data
//   range.png       the raw 16-bit range values exactly as the camera sent them
//                   (rows = profiles), lossless; `missing_value` marks no data
// Everything needed to rebuild the calibrated map bit for bit is in the pair.
#include <cstdint>
#include <string>
#include <vector>

#include "core/range_map.h"

namespace pickcell {

// world = offset + scale * sensor, per axis (SFNC Scan3dCoordinateScale/Offset).
struct LinearAxis {
    double scale = 1.0;
    double offset = 0.0;
    double apply(double v) const { return offset + scale * v; }
};

// Sensor (column, range value) -> world (x, z) in mm. y comes per row from the
// stage (RowInfo::y_mm), because the camera calibration does not fix it.
struct SensorToWorld {
    LinearAxis x;  // column index within the recorded width -> x mm
    LinearAxis z;  // raw range value -> z mm
    // Per recorded column, added after z (a sensor calibration's column table,
    // acquisition.column_correction_file): z(c, v) = z.apply(v) + z_column_offset_mm[c].
    // Empty = none; otherwise one entry per column.
    std::vector<double> z_column_offset_mm;
};

struct CameraIdentity {
    std::string vendor;
    std::string model;
    std::string serial;
    std::string firmware;
    std::string address;
};

struct ScanSettings {
    int roi_offset = 0;            // first sensor column of the recorded width
    int profiles_per_block = 512;  // GigE Vision frame height
    double profile_rate_hz = 0.0;  // nominal, 0 = unknown
    double exposure_us = 0.0;      // 0 = unknown
    double y_spacing_mm = 0.0;     // nominal stage step per profile, 0 = unknown
    std::string trigger = "none";  // none | software | encoder | line
};

struct Recording {
    int rows = 0;
    int cols = 0;
    std::vector<uint16_t> raw;  // rows * cols, row-major
    uint16_t missing_value = 0;
    SensorToWorld sensor_to_world;
    std::vector<RowInfo> row_info;  // one per row
    CameraIdentity camera;
    ScanSettings scan;
    std::string pickcell_version;
    std::string created;  // ISO 8601 UTC, informative only
};

// The calibrated map of a recording: x from the column, z from the raw value,
// y from the row's stage position; missing values become NaN.
RangeMap toRangeMap(const Recording& rec);

// Checksum of the raw values (FNV-1a 64 over little-endian bytes), hex.
std::string rawChecksum(const std::vector<uint16_t>& raw);

// Throws FileError naming the file and the problem.
void saveRecording(const Recording& rec, const std::string& dir);
Recording loadRecording(const std::string& dir);

// True if dir looks like a recording folder (has recording.yaml).
bool isRecording(const std::string& dir);

}  // namespace pickcell
