#include "sim/sensor.h"

#include <cmath>

#include "core/version.h"

namespace pickcell::sim {

SensorParams idealSensor(SensorParams p) {
    p.noise_sigma_mm = 0.0;
    p.mixed_probability = 0.0;
    p.outlier_probability = 0.0;
    p.plate_texture_mm = 0.0;
    p.start_speed_fraction = 1.0;
    p.speed_ripple_fraction = 0.0;
    return p;
}

StageTrack stageTrack(const SensorParams& p) {
    constexpr double kTwoPi = 6.283185307179586;
    const double vn = p.y_spacing_mm * p.profile_rate_hz;
    const double f0 = p.start_speed_fraction, T = p.ramp_time_s;
    StageTrack track;
    for (int k = 0; k < p.profiles; ++k) {
        const double t = k / p.profile_rate_hz;
        // Ramp: s = vn (f0 t + (1 - f0) t^2 / 2T) until T, then constant speed.
        double s = 0.0;
        if (T <= 0.0 || f0 >= 1.0) {
            s = vn * t;
        } else if (t < T) {
            s = vn * (f0 * t + (1 - f0) * t * t / (2 * T));
        } else {
            s = vn * (f0 * T + (1 - f0) * T / 2) + vn * (t - T);
        }
        // Ripple: integral of a vn sin(2 pi f t) = a vn (1 - cos(2 pi f t)) / (2 pi f).
        if (p.speed_ripple_fraction > 0 && p.speed_ripple_hz > 0) {
            const double w = kTwoPi * p.speed_ripple_hz;
            s += p.speed_ripple_fraction * vn * (1 - std::cos(w * t)) / w;
        }
        track.y_mm.push_back(p.y_start_mm + s);
        track.t_s.push_back(t);
    }
    return track;
}

pickcell::Recording emptyRecording(const SensorParams& p) {
    pickcell::Recording rec;
    rec.rows = p.profiles;
    rec.cols = p.columns;
    rec.missing_value = 0;
    rec.sensor_to_world.x = {p.x_spacing_mm, p.x_origin_mm};
    rec.sensor_to_world.z = {p.z_scale_mm, p.z_offset_mm};
    rec.camera = {"pickcell", "SimRanger", p.serial, std::string("pickcell-sim ") + kVersion, ""};
    rec.scan.roi_offset = 0;
    rec.scan.profiles_per_block = p.profiles_per_block;
    rec.scan.profile_rate_hz = p.profile_rate_hz;
    rec.scan.exposure_us = p.exposure_us;
    rec.scan.y_spacing_mm = p.y_spacing_mm;
    rec.scan.trigger = "none";
    return rec;
}

}  // namespace pickcell::sim
