#pragma once
// A step-gauge scan built analytically: the true heights of a gauge on the
// plate, seen through a known mis-calibration (the inverse of the model of
// calibration/sensor_calibration.h), with seeded noise, mixed points at the
// step edges, outliers and the camera's 16-bit range quantisation.
#include <cmath>
#include <random>

#include "calibration/sensor_calibration.h"
#include "core/recording.h"

namespace pickcell::testing {

struct GaugeScene {
    StepGauge gauge{{{5.0, 30.0}, {10.0, 30.0}, {15.0, 30.0}, {20.0, 30.0}}};
    double gauge_x_mm = 30.0;  // x of the first step's left edge
    double gauge_y_min_mm = 30.0, gauge_y_max_mm = 120.0;
    int rows = 300, cols = 400;
    double x_spacing_mm = 0.5, y_spacing_mm = 0.5;
    double noise_mm = 0.02;             // Gaussian range noise
    double mixed_probability = 0.3;     // an edge cell takes a height between the levels
    double outlier_probability = 1e-4;  // a spurious value anywhere in the range
    SensorCalibration truth;            // what the fit has to find

    // True height above the plate at (x, y).
    double height(double x, double y) const {
        if (y < gauge_y_min_mm || y > gauge_y_max_mm || x < gauge_x_mm) return 0.0;
        double edge = gauge_x_mm;
        for (const StepGauge::Step& s : gauge.steps) {
            edge += s.width_mm;
            if (x < edge) return s.height_mm;
        }
        return 0.0;
    }
};

// The recording a camera with Scan3d z = -10 + 0.01 v would send.
inline Recording gaugeRecording(const GaugeScene& g, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, g.noise_mm);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Recording rec;
    rec.rows = g.rows;
    rec.cols = g.cols;
    rec.sensor_to_world.x = {g.x_spacing_mm, 0.0};
    rec.sensor_to_world.z = {0.01, -10.0};
    rec.scan.y_spacing_mm = g.y_spacing_mm;
    rec.raw.assign(static_cast<std::size_t>(g.rows) * g.cols, 0);
    rec.row_info.resize(static_cast<std::size_t>(g.rows));
    const SensorCalibration& t = g.truth;
    for (int r = 0; r < g.rows; ++r) {
        const double y = g.y_spacing_mm * r;
        rec.row_info[static_cast<std::size_t>(r)] = {y, r * 1e-3, r};
        for (int c = 0; c < g.cols; ++c) {
            const double x = g.x_spacing_mm * c;
            double h = g.height(x, y);
            const double left = g.height(x - g.x_spacing_mm, y);
            const double right = g.height(x + g.x_spacing_mm, y);
            if ((left != h || right != h) && unit(rng) < g.mixed_probability) {
                h = std::min(left, right) + unit(rng) * std::abs(right - left);
            }
            if (unit(rng) < g.outlier_probability) h = 40.0 * unit(rng);
            const double k = t.column_correction_mm.empty()
                                 ? 0.0
                                 : t.column_correction_mm[static_cast<std::size_t>(c)];
            // Inverse of z_cal = s z + o + tan(a) x + tan(b) y + k[c].
            const double z = (h - t.range_offset_mm - std::tan(t.tilt_x_rad) * x -
                              std::tan(t.tilt_y_rad) * y - k) /
                                 t.range_scale +
                             noise(rng);
            const long v = std::lround((z + 10.0) / 0.01);
            rec.raw[static_cast<std::size_t>(r) * g.cols + c] =
                static_cast<uint16_t>(std::clamp<long>(v, 1, 65535));
        }
    }
    return rec;
}

inline SensorCalibration misCalibration() {
    SensorCalibration t;
    t.range_scale = 1.012;
    t.range_offset_mm = 3.4;
    t.tilt_x_rad = 0.6 * M_PI / 180.0;
    t.tilt_y_rad = -0.35 * M_PI / 180.0;
    return t;
}

}  // namespace pickcell::testing
