#pragma once
// ProfileCamera: one GigE Vision laser-triangulation camera, driven through Aravis.
//
//   ProfileCamera cam(params.acquisition);
//   CameraStatus s = cam.open();            // connect, identity, configure, Scan3d
//   ScanResult scan = cam.grabScan();       // one pass under the laser
//   if (scan.ok()) saveRecording(scan.recording, dir);
//
// The camera is opened by address only (no discovery broadcast). Every expected failure
// (no camera, camera controlled by someone else, wrong pixel format, ROI rejected, camera
// gone mid-scan) comes back as a status with a message naming the problem; the object
// then stays usable: open() again reconnects. A dead camera's Aravis teardown can take
// ~20 s; it runs on a background thread and never blocks the caller.
#include <cstdint>
#include <memory>
#include <string>

#include "acquisition/acquisition_params.h"
#include "core/recording.h"

namespace pickcell {

struct CameraStatus {
    enum class Code {
        kNotOpened,  // open() was not called
        kOk,
        kBadConfig,      // the parameters cannot work (message names the key)
        kNotFound,       // no camera answers at the address
        kNotController,  // another client controls the camera
        kWrongCamera,    // serial mismatch, not a 3D camera, wrong pixel format
        kRejected,       // the camera refused a setting (ROI, rate, ...)
        kCameraLost,     // the camera stopped answering
        kError,          // any other Aravis failure
    };
    Code code = Code::kNotOpened;
    std::string message = "open() was not called";
    bool ok() const { return code == Code::kOk; }
};

// What the camera says about its data (SFNC Scan3d* and the stage registers).
struct Scan3dInfo {
    LinearAxis coordinate_a;  // sensor column -> x, mm
    LinearAxis coordinate_c;  // raw range value -> z, mm
    bool invalid_data_flag = false;
    double invalid_data_value = 0.0;  // raw value of a missing point
    std::string distance_unit;        // "Millimeter"
    double encoder_resolution_mm = 0.0;
    double stage_y_origin_mm = 0.0;
    int sensor_width = 0;
    int max_profiles_per_block = 0;
};

struct ScanStatistics {
    int attempts = 0;                   // scans requested (re-requests after a bad block included)
    int blocks = 0;                     // blocks of the returned scan
    int incomplete_buffers = 0;         // buffers with missing packets or other errors
    int lost_blocks = 0;                // blocks never seen or whose block info was overwritten
    int discarded_blocks = 0;           // idle blocks and blocks of older scans
    int timeouts = 0;                   // block waits that timed out
    uint64_t lost_packets = 0;          // stream's missing-packet count during this scan
    double last_block_to_map_ms = 0.0;  // last block popped -> recording and range map complete
    double last_block_info_ms = 0.0;    // ... of which reading its block info (GVCP round trips)
};

struct ScanResult {
    enum class Status {
        kNotGrabbed,  // pessimistic start
        kOk,
        kNotOpen,     // open() failed or was not called
        kIncomplete,  // every attempt lost or damaged a block: no map is handed on
        kNoScan,      // the camera has no scan to give (simulator source exhausted)
        kCameraLost,  // no block for max_timeouts x timeout: the camera is gone
        kError,
    };
    Status status = Status::kNotGrabbed;
    std::string message = "grabScan() was not called";
    Recording recording;  // complete and calibrated only when ok()
    // The calibrated map of `recording`, built block by block as they arrive so only the last
    // block is converted after the scan ends; bit-identical to toRangeMap(recording), which
    // carries the ROI's slice of a column correction (acquisition.column_correction_file) in
    // sensor_to_world.z_column_offset_mm. Empty unless ok().
    RangeMap map;
    ScanStatistics stats;
    bool ok() const { return status == Status::kOk; }
};

class ProfileCamera {
  public:
    explicit ProfileCamera(AcquisitionParams params);  // no I/O
    ~ProfileCamera();
    ProfileCamera(const ProfileCamera&) = delete;
    ProfileCamera& operator=(const ProfileCamera&) = delete;

    // Connects (closing any previous connection), checks the serial, reads identity and
    // Scan3d features, configures the camera and starts the acquisition.
    CameraStatus open();
    // Grabs one complete scan (software trigger: triggers it; free: the next whole scan).
    ScanResult grabScan();
    // Stops acquisition and releases the camera; never blocks on a dead camera.
    void close();

    bool isOpen() const;
    const CameraStatus& status() const;
    const CameraIdentity& identity() const;
    const Scan3dInfo& scan3d() const;
    const AcquisitionParams& params() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace pickcell
