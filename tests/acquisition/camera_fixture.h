#pragma once
// A simulated camera on 127.0.0.1 serving a synthetic scan, and matching client params.
#include <gtest/gtest.h>

#include <memory>

#include "acquisition/profile_camera.h"
#include "simcam/sim_camera_server.h"
#include "tests/acquisition/synthetic_scan.h"

namespace pickcell::test {

inline SimCameraParams serverParamsFor(const SyntheticScanSpec& spec) {
    SimCameraParams p = simCameraParamsFor(syntheticScan(spec));
    p.encoder_resolution_mm = spec.encoder_resolution_mm;
    p.stage_y_origin_mm = spec.y_origin_mm;
    p.default_line_rate_hz = spec.profile_rate_hz;
    return p;
}

inline AcquisitionParams clientParamsFor(const SyntheticScanSpec& spec) {
    AcquisitionParams a;
    a.address = "127.0.0.1";
    a.profiles_per_block = 256;
    a.profiles_per_scan = spec.rows;
    a.profile_rate_hz = spec.profile_rate_hz;
    a.exposure_us = 20.0;
    a.trigger = "software";
    a.packet_size = 8192;
    return a;
}

class CameraTest : public testing::Test {
  protected:
    void serve(const SyntheticScanSpec& spec, SimCameraParams params) {
        const Recording rec = syntheticScan(spec);
        server_ = std::make_unique<SimCameraServer>(params, [rec] { return rec; });
    }
    void serve(const SyntheticScanSpec& spec = {}) { serve(spec, serverParamsFor(spec)); }

    SyntheticScanSpec spec_;
    std::unique_ptr<SimCameraServer> server_;
};

}  // namespace pickcell::test
