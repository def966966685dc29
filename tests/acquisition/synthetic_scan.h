#pragma once
// A known scan, built in code: a smooth surface with a shadow band, taken while the stage
// accelerates, cruises and brakes, so y per row is non-uniform (the paper's ramps).
#include <cmath>
#include <cstdint>

#include "core/recording.h"

namespace pickcell::test {

struct SyntheticScanSpec {
    int rows = 1000;
    int cols = 640;
    double x_scale_mm = 0.1, x_offset_mm = -32.0;   // Scan3d CoordinateA (sensor column)
    double z_scale_mm = 0.0625, z_offset_mm = 0.0;  // Scan3d CoordinateC (raw value)
    double profile_rate_hz = 20000.0;               // timestamps: row / rate (exact in us)
    double encoder_resolution_mm = 0.005;           // mm per count
    double y_origin_mm = 12.5;                      // y of encoder count 0
    double cruise_speed_mm_s = 400.0;
    double ramp_fraction = 0.25;  // of the rows spent accelerating/braking
};

// True height of the surface at sensor column c, row r, mm (missing in the shadow band).
inline double syntheticHeight(int r, int c) {
    return 20.0 + 6.0 * std::sin(c * 0.02) * std::cos(r * 0.013) + 0.004 * c;
}
inline bool syntheticShadow(const SyntheticScanSpec& s, int r, int c) {
    return c >= s.cols / 2 && c < s.cols / 2 + 25 && r % 97 < 60;
}

// Stage position at time t under a trapezoidal speed profile over the whole scan.
inline double syntheticStageMm(const SyntheticScanSpec& s, double t) {
    const double total = s.rows / s.profile_rate_hz;
    const double tr = s.ramp_fraction * total;  // ramp duration
    const double a = s.cruise_speed_mm_s / tr;
    if (t < tr) return 0.5 * a * t * t;
    const double y_ramp = 0.5 * a * tr * tr;
    if (t < total - tr) return y_ramp + s.cruise_speed_mm_s * (t - tr);
    const double tb = t - (total - tr);
    return y_ramp + s.cruise_speed_mm_s * (total - 2 * tr) + s.cruise_speed_mm_s * tb -
           0.5 * a * tb * tb;
}

// The scan as the camera would record it; y_mm = origin + resolution * encoder exactly.
inline Recording syntheticScan(const SyntheticScanSpec& s = {}) {
    Recording rec;
    rec.rows = s.rows;
    rec.cols = s.cols;
    rec.missing_value = 0;
    rec.sensor_to_world.x = {s.x_scale_mm, s.x_offset_mm};
    rec.sensor_to_world.z = {s.z_scale_mm, s.z_offset_mm};
    rec.raw.resize(static_cast<std::size_t>(s.rows) * s.cols);
    for (int r = 0; r < s.rows; ++r) {
        for (int c = 0; c < s.cols; ++c) {
            const double z = syntheticHeight(r, c);
            const long v = std::lround((z - s.z_offset_mm) / s.z_scale_mm);
            rec.raw[static_cast<std::size_t>(r) * s.cols + c] =
                syntheticShadow(s, r, c) ? 0 : static_cast<uint16_t>(v);
        }
        RowInfo info;
        info.timestamp_s = 1000.0 + r / s.profile_rate_hz;
        info.encoder =
            std::llround(syntheticStageMm(s, r / s.profile_rate_hz) / s.encoder_resolution_mm);
        info.y_mm = s.y_origin_mm + s.encoder_resolution_mm * static_cast<double>(info.encoder);
        rec.row_info.push_back(info);
    }
    rec.scan.profile_rate_hz = s.profile_rate_hz;
    return rec;
}

}  // namespace pickcell::test
