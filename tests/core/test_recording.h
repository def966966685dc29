#pragma once
// A small recording with known content for the core tests.
#include <random>

#include "core/recording.h"

namespace pickcell::testing {

inline Recording makeRecording(int rows = 40, int cols = 60, uint32_t seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> value(0, 65535);
    Recording rec;
    rec.rows = rows;
    rec.cols = cols;
    rec.raw.resize(static_cast<std::size_t>(rows) * cols);
    for (std::size_t i = 0; i < rec.raw.size(); ++i) {
        rec.raw[i] = i % 11 == 0 ? 0 : static_cast<uint16_t>(value(rng));  // some missing
    }
    rec.sensor_to_world.x = {0.1666666666666667, -12.345678901234567};
    rec.sensor_to_world.z = {0.0625, -3.3};
    rec.row_info.resize(rows);
    for (int r = 0; r < rows; ++r) {
        // Accelerating stage: y not linear in r, irrational-looking doubles.
        rec.row_info[r] = {0.1 * r + 0.001 * r * r + 1.0 / 3.0, r * 0.0002 + 1e-9, 1000 + 3 * r};
    }
    rec.camera = {"SICK", "Ranger3", "12345678", "3.1.2", "127.0.0.1"};
    rec.scan.roi_offset = 64;
    rec.scan.profiles_per_block = 16;
    rec.scan.profile_rate_hz = 5000;
    rec.scan.exposure_us = 80;
    rec.scan.y_spacing_mm = 0.1;
    rec.scan.trigger = "encoder";
    return rec;
}

}  // namespace pickcell::testing
