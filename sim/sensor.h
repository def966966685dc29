#pragma once
// The simulated laser-triangulation profile camera ("SimRanger").
//
// Geometry (frame W = GR of method.md §1, mm):
//  - The laser is a fan from the point L = (laser_x, y_k, laser_height): its
//    plane is vertical, y = y_k, where y_k is the stage position of profile k
//    (the stage carries the scene; equivalently the plane sweeps the scene).
//    A surface point is lit iff the segment to L is free: parts cast laser
//    shadows sideways in x, more the farther they are from laser_x.
//  - The camera is telecentric (orthographic), its axis in the y-z plane at
//    the triangulation angle theta from the laser plane, looking down from +y:
//    a lit point p is seen iff the ray p + t (0, sin theta, cos theta) is free,
//    so parts hide a band of length h tan(theta) on their -y side (camera
//    occlusion).
//  - The camera output is rectified, as a Ranger3's calibrated output: column
//    c is x = x_origin + x_spacing c, and the 16-bit value v encodes height,
//    z = z_offset + z_scale v (Coord3D_C16); v = 0 means no data. Each cell
//    reports the top surface at (x_c, y_k) when it is both lit and seen.
//  - The recorded y of a profile is the stage position plus an unknown
//    origin offset (method.md §1), with an encoder count per profile.
#include <string>

#include "core/recording.h"

namespace pickcell::sim {

struct SensorParams {
    // Sampling.
    int columns = 1280;
    double x_origin_mm = 0.0;      // x of column 0
    double x_spacing_mm = 0.15;    // rectified column pitch
    int profiles = 1280;           // one scan
    double y_start_mm = 0.0;       // true stage position of profile 0
    double y_spacing_mm = 0.15;    // nominal stage step per profile
    int profiles_per_block = 512;  // GigE Vision frame height
    // Triangulation.
    double triangulation_angle_deg = 45.0;
    double laser_height_mm = 300.0;  // fan origin above the plate
    double laser_x_mm = 96.0;        // fan origin along the laser line
    // Range coding and measuring range.
    double z_offset_mm = -10.0;  // z of value 0
    double z_scale_mm = 0.06;    // quantisation step; make it small to "turn quantisation off"
    double z_max_mm = 100.0;     // top of the measuring range; higher points are missing
    // Stage motion: profiles are time-triggered at profile_rate_hz; the stage
    // starts at start_speed_fraction of its nominal speed, accelerates
    // uniformly for ramp_time_s, and carries a sinusoidal speed ripple.
    double profile_rate_hz = 2000.0;
    double exposure_us = 100.0;
    double start_speed_fraction = 0.85;  // 1 = no ramp
    double ramp_time_s = 0.1;
    double speed_ripple_fraction = 0.005;  // 0 = off
    double speed_ripple_hz = 7.0;
    double encoder_mm_per_tick = 0.005;
    double y_origin_offset_mm = 0.0;  // added to the recorded y (calibration must find it)
    // Imperfections (0 = off).
    double noise_sigma_mm = 0.02;       // Gaussian range noise
    double mixed_jump_mm = 1.0;         // a height step above this makes an edge...
    double mixed_probability = 0.3;     // ...whose cells become mixed points with this probability
    double outlier_probability = 2e-5;  // per cell: a spurious value anywhere in the range
    double plate_texture_mm = 0.02;     // amplitude of the plate's surface texture
    double plate_texture_period_mm = 4.0;
    // Ground truth: part A is "over" part B when at least this many cells'
    // vertical rays meet A before B...
    int min_overlap_cells = 3;
    // ... and meet B below A's solid, or at most this far inside it above
    // where they leave it: parts resting on each other sink into each other
    // by up to the rigid-body shapes' error (the blob's hull lies up to about
    // 1 mm inside its mesh); deeper inside, the meshes interpenetrate and no
    // part lies on the other there (render.cpp, partsBelow).
    double max_sink_mm = 2.0;
    std::string serial = "SIM-0001";

    template <class V>
    void visit(V& v) {
        v.number("columns", columns, "profile width", 16, 8192, "columns");
        v.number("x_origin_mm", x_origin_mm, "x of column 0", -1e4, 1e4, "mm");
        v.number("x_spacing_mm", x_spacing_mm, "column pitch", 1e-3, 10.0, "mm");
        v.number("profiles", profiles, "profiles per scan", 1, 200000, "profiles");
        v.number("y_start_mm", y_start_mm, "stage position of profile 0", -1e4, 1e4, "mm");
        v.number("y_spacing_mm", y_spacing_mm, "nominal stage step per profile", 1e-3, 10.0, "mm");
        v.number("profiles_per_block", profiles_per_block, "GigE Vision frame height", 1, 65535,
                 "profiles");
        v.number("triangulation_angle_deg", triangulation_angle_deg, "camera axis to laser plane",
                 5.0, 80.0, "deg");
        v.number("laser_height_mm", laser_height_mm, "laser fan origin above the plate", 50.0,
                 5000.0, "mm");
        v.number("laser_x_mm", laser_x_mm, "laser fan origin along x", -1e4, 1e4, "mm");
        v.number("z_offset_mm", z_offset_mm, "z of range value 0", -1e4, 1e4, "mm");
        v.number("z_scale_mm", z_scale_mm, "z per range count (quantisation)", 1e-4, 1.0, "mm");
        v.number("z_max_mm", z_max_mm, "top of the measuring range", -1e4, 1e4, "mm");
        v.number("profile_rate_hz", profile_rate_hz, "profiles per second", 1.0, 1e6, "Hz");
        v.number("exposure_us", exposure_us, "exposure time", 1.0, 1e6, "us");
        v.number("start_speed_fraction", start_speed_fraction, "start speed / nominal", 0.05, 1.0,
                 "");
        v.number("ramp_time_s", ramp_time_s, "acceleration ramp", 0.0, 100.0, "s");
        v.number("speed_ripple_fraction", speed_ripple_fraction, "speed ripple amplitude", 0.0, 0.5,
                 "");
        v.number("speed_ripple_hz", speed_ripple_hz, "speed ripple frequency", 0.0, 1e4, "Hz");
        v.number("encoder_mm_per_tick", encoder_mm_per_tick, "encoder resolution", 1e-5, 10.0,
                 "mm");
        v.number("y_origin_offset_mm", y_origin_offset_mm, "offset of the recorded y", -1e4, 1e4,
                 "mm");
        v.number("noise_sigma_mm", noise_sigma_mm, "Gaussian range noise", 0.0, 10.0, "mm");
        v.number("mixed_jump_mm", mixed_jump_mm, "height step that makes mixed points", 0.0, 1e3,
                 "mm");
        v.number("mixed_probability", mixed_probability, "chance of a mixed point at a step", 0.0,
                 1.0, "");
        v.number("outlier_probability", outlier_probability, "chance of an outlier per cell", 0.0,
                 1.0, "");
        v.number("plate_texture_mm", plate_texture_mm, "plate texture amplitude", 0.0, 10.0, "mm");
        v.number("plate_texture_period_mm", plate_texture_period_mm, "plate texture period", 0.1,
                 1e3, "mm");
        v.number("min_overlap_cells", min_overlap_cells, "cells that make A over B", 1, 1000000,
                 "cells");
        v.number("max_sink_mm", max_sink_mm,
                 "B met inside A's solid deeper than this above A's underside is not under A", 0.0,
                 1e3, "mm");
        v.text("serial", serial, "device serial number");
    }
};

// Noise-free, ideal sensor: no noise, mixed points, outliers, texture, ramp or
// ripple; quantisation stays (the 16-bit coding has to have a step).
SensorParams idealSensor(SensorParams p = {});

// True stage position (W) and camera time of every profile, from the motion
// model: v(t) = v_n [f0 + (1 - f0) min(t / T, 1)] + a v_n sin(2 pi f t), with
// v_n = y_spacing * rate, integrated in closed form.
struct StageTrack {
    std::vector<double> y_mm;
    std::vector<double> t_s;
};
StageTrack stageTrack(const SensorParams& p);

// The Recording's fixed fields: geometry, identity, scan settings; raw empty.
pickcell::Recording emptyRecording(const SensorParams& p);

}  // namespace pickcell::sim
