#pragma once
#include <string>

namespace pickcell {

// The `acquisition` section of cell.yaml: how to drive the profile camera.
struct AcquisitionParams {
    std::string address = "127.0.0.1";   // camera IPv4 address (opened directly, no broadcast)
    std::string serial;                  // expected serial number; empty = accept any
    int roi_width = 0;                   // columns per profile; 0 = full sensor width
    int roi_offset = 0;                  // first sensor column
    int profiles_per_block = 512;        // profiles per GigE Vision frame
    int profiles_per_scan = 2048;        // profiles of one pass under the laser
    double profile_rate_hz = 5000.0;     // profiles per second (AcquisitionLineRate)
    double exposure_us = 100.0;          // exposure time per profile
    std::string trigger = "software";    // software: one scan per trigger; free: continuous
    int packet_size = 8192;              // GVSP packet size, bytes (set by hand, see docs)
    int block_timeout_ms = 500;          // one block not arriving within this is a timeout
    int max_timeouts = 3;                // consecutive timeouts before the camera counts as lost
    int scan_attempts = 2;               // a scan with a lost/incomplete block is re-requested
    int stream_buffers = 16;             // Aravis stream buffers (one block each)
    int socket_buffer_bytes = 4 << 20;   // fixed receive buffer; the default loses bursts
    std::string y_source = "encoder";    // encoder: y from per-profile encoder counts
    double encoder_resolution_mm = 0.0;  // mm per count; 0 = the camera's EncoderResolution
    double stage_speed_mm_s = 100.0;     // stage speed for y_source: constant
    double y_offset_mm = 0.0;            // added to the camera's StageYOrigin (y compensation)
    std::string column_correction_file;  // per-sensor-column z offsets, mm; empty = none

    template <class V>
    void visit(V& v) {
        v.text("address", address, "camera IPv4 address; opened directly, never by broadcast");
        v.text("serial", serial, "expected serial number; empty accepts any camera");
        v.number("roi_width", roi_width, "columns per profile, 0 = full sensor width", 0, 16384,
                 "columns");
        v.number("roi_offset", roi_offset, "first sensor column of the ROI", 0, 16383, "columns");
        v.number("profiles_per_block", profiles_per_block, "profiles per GigE Vision frame", 1,
                 16384, "profiles");
        v.number("profiles_per_scan", profiles_per_scan, "profiles of one scan", 1, 1000000,
                 "profiles");
        v.number("profile_rate_hz", profile_rate_hz, "profile rate", 1.0, 200000.0, "Hz");
        v.number("exposure_us", exposure_us, "exposure time per profile", 1.0, 100000.0, "us");
        v.choice("trigger", trigger, "software: one scan per trigger; free: free-running",
                 {"software", "free"});
        v.number("packet_size", packet_size, "GVSP packet size", 576, 65000, "bytes");
        v.number("block_timeout_ms", block_timeout_ms, "wait for one block before a timeout", 10,
                 60000, "ms");
        v.number("max_timeouts", max_timeouts, "consecutive timeouts before the camera is lost", 1,
                 100, "");
        v.number("scan_attempts", scan_attempts,
                 "tries per scan; a scan with a lost or incomplete block is re-requested", 1, 10,
                 "");
        v.number("stream_buffers", stream_buffers, "stream buffers of one block each", 2, 1024, "");
        v.number("socket_buffer_bytes", socket_buffer_bytes, "fixed stream socket buffer", 65536,
                 1 << 30, "bytes");
        v.choice("y_source", y_source,
                 "encoder: y from per-profile encoder counts; constant: speed x time",
                 {"encoder", "constant"});
        v.number("encoder_resolution_mm", encoder_resolution_mm,
                 "encoder resolution, 0 = the camera's EncoderResolution", -1000.0, 1000.0,
                 "mm/count");
        v.number("stage_speed_mm_s", stage_speed_mm_s, "stage speed for y_source: constant",
                 -10000.0, 10000.0, "mm/s");
        v.number("y_offset_mm", y_offset_mm, "y shift added to the camera's stage origin",
                 -100000.0, 100000.0, "mm");
        v.text("column_correction_file", column_correction_file,
               "per-column z offsets (mm, one line per sensor column); empty = none");
    }
};

}  // namespace pickcell
