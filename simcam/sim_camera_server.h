#pragma once
// A simulated Ranger3-class profile camera served as a real GigE Vision device.
//
// Aravis' GV fake camera speaks GVCP/GVSP; this class gives it a 3D camera's GenICam
// description (simcam/genicam_xml.cpp) and fills every block it sends from the scans a
// ScanSource hands over. One scan = one Recording: its rows are the profiles, cropped to
// ScanLength and to the client's ROI, sent in blocks of Height profiles. Per-profile
// encoder counts and timestamps travel in the block-info ring (acquisition/block_info.h).
//
// Trigger: with TriggerMode On / Source Software, one TriggerSoftware starts one scan and
// its blocks stream at the block period; a trigger during a scan starts the next scan
// right after it. With TriggerMode Off scans follow each other without pause.
// Pacing: one block per Height / AcquisitionLineRate seconds, so a scan never leaves as
// one burst that the receiver's socket buffer cannot hold (docs gige.md).
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/recording.h"

namespace pickcell {

// Called, from a server thread and one call at a time, for each new scan; nullopt means
// the scene source is exhausted (the camera then sends idle blocks marked as such).
using ScanSource = std::function<std::optional<Recording>()>;

struct SimCameraParams {
    std::string address = "127.0.0.1";  // loopback address to serve on (GVCP port 3956)
    std::string vendor = "pickcell";
    std::string model = "SimRanger3";  // written over the fake camera's fixed "Fake"
    std::string serial = "SIM0001";    // at most 15 characters
    std::string firmware = "1.0.0";
    int sensor_width = 1280;  // columns; every served Recording has this many
    int default_profiles_per_block = 512;
    double default_line_rate_hz = 5000.0;  // profiles/s until the client sets it
    SensorToWorld sensor_to_world;         // Scan3d A (sensor column -> x), C (raw -> z)
    uint16_t missing_value = 0;            // Scan3dInvalidDataValue
    double encoder_resolution_mm = 0.01;   // EncoderResolution, mm per count
    double stage_y_origin_mm = 0.0;        // StageYOrigin: y of encoder count 0
    bool offer_coord3d = true;             // false: a 2D camera offering Mono16 only (tests)
    // true: the next scan is asked of the source while this one streams (a slow
    // renderer overlaps the stream); false: when the scan starts, so a scene that
    // changes between scans (serve --simulate) is always scanned as it is now.
    bool prefetch = true;

    bool isValid(std::string* error = nullptr) const;
};

// Camera parameters that describe the recording's own geometry (width, Scan3d axes,
// missing value); encoder resolution and origin stay as given.
SimCameraParams simCameraParamsFor(const Recording& rec, SimCameraParams base = {});

class SimCameraServer {
  public:
    // Starts serving. Throws Error if the parameters are invalid or the GVCP port on the
    // address is taken (the fake camera itself would fail silently).
    SimCameraServer(const SimCameraParams& params, ScanSource source);
    ~SimCameraServer();  // stops serving; the camera vanishes from the network at once
    SimCameraServer(const SimCameraServer&) = delete;
    SimCameraServer& operator=(const SimCameraServer&) = delete;

    // Scans started so far.
    int scansServed() const;
    // Blocks sent so far (scan and idle blocks).
    long blocksSent() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace pickcell
