// A known scene rendered by the simulator (Embree sensor model, stage accelerating from 30 %
// of its speed, with ripple), served as a GigE Vision camera and scanned with ProfileCamera:
// the calibrated map equals the simulator's own map, z and x exactly (the same raw values
// and Scan3d axes), y within the encoder's quantisation at every row.
#include <gtest/gtest.h>

#include <cmath>

#include "acquisition/profile_camera.h"
#include "simcam/serve.h"
#include "simcam/sim_camera_server.h"
#include "tests/sim/sim_fixture.h"

namespace pickcell::test {
namespace {

using sim::testing::pose;

sim::SensorParams rampSensor() {
    sim::SensorParams p = sim::idealSensor(sim::testing::smallSensor());  // 500 x 500, 0.2 mm
    p.profile_rate_hz = 2000.0;                                           // a 0.25 s scan
    p.start_speed_fraction = 0.3;    // starts at 30 % of its speed...
    p.ramp_time_s = 0.1;             // ...and reaches it after 200 profiles
    p.speed_ripple_fraction = 0.02;  // then keeps a 2 % ripple
    p.speed_ripple_hz = 9.0;
    p.encoder_mm_per_tick = 0.005;
    p.y_origin_offset_mm = 3.25;  // the recorded y's origin shift
    p.profiles_per_block = 128;   // 500 profiles: three full blocks and a short one
    return p;
}

TEST(SimulatedSceneOverGigE, ScanEqualsTheSimulatorsMapUnderASpeedRamp) {
    sim::Scene scene = sim::testing::emptyScene();
    scene.parts.push_back({"box", pose(75.1, 32.55, 6.0)});
    scene.parts.push_back({"pin", pose(25.0, 60.0, 5.0, 90.0)});
    const sim::SensorParams sensor = rampSensor();
    const sim::RenderResult rendered = sim::render(scene, sim::PartLibrary::standard(), sensor, 11);
    ASSERT_TRUE(rendered.ok) << rendered.message;
    const Recording& truth = rendered.recording;
    const RangeMap want = toRangeMap(truth);

    SimCameraParams cam_params;
    cam_params.encoder_resolution_mm = sensor.encoder_mm_per_tick;
    cam_params.default_line_rate_hz = sensor.profile_rate_hz;
    cam_params = simCameraParamsFor(truth, cam_params);
    SimCameraServer server(cam_params, recordingSource({truth}));

    AcquisitionParams a;
    a.profiles_per_block = sensor.profiles_per_block;
    a.profiles_per_scan = sensor.profiles;
    a.profile_rate_hz = sensor.profile_rate_hz;
    a.exposure_us = sensor.exposure_us;
    a.y_source = "encoder";
    a.y_offset_mm = sensor.y_origin_offset_mm;  // the cell's y compensation
    a.scan_attempts = 3;  // the first frame may arrive before the socket buffer is set
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    EXPECT_EQ(scan.stats.blocks, 4);
    const RangeMap& got = scan.map;
    ASSERT_EQ(got.rows(), want.rows());
    ASSERT_EQ(got.cols(), want.cols());
    EXPECT_EQ(scan.recording.raw, truth.raw);

    // y: encoder count x resolution + origin, against the simulator's true stage position.
    const double y_tol = sensor.encoder_mm_per_tick / 2 + 1e-9;
    for (int r = 0; r < got.rows(); ++r) {
        ASSERT_EQ(got.row_info[r].encoder, truth.row_info[r].encoder) << "row " << r;
        ASSERT_NEAR(got.row_info[r].y_mm, truth.row_info[r].y_mm, y_tol) << "row " << r;
    }
    // Every cell: same validity, x and z exact, y within the encoder step (plus float).
    int valid = 0;
    for (int r = 0; r < got.rows(); ++r) {
        for (int c = 0; c < got.cols(); ++c) {
            const Point3f &p = got.at(r, c), &q = want.at(r, c);
            ASSERT_EQ(p.valid(), q.valid()) << "cell " << r << "," << c;
            if (!p.valid()) continue;
            ++valid;
            ASSERT_EQ(p.x, q.x) << "cell " << r << "," << c;
            ASSERT_EQ(p.z, q.z) << "cell " << r << "," << c;
            ASSERT_NEAR(p.y, q.y, y_tol + 1e-5) << "cell " << r << "," << c;
        }
    }
    EXPECT_GT(valid, got.rows() * got.cols() * 8 / 10);
    // The ramp is in the data: the first steps are ~30 % of the cruise step.
    const double first = got.row_info[1].y_mm - got.row_info[0].y_mm;
    const double cruise = got.row_info[400].y_mm - got.row_info[399].y_mm;
    EXPECT_NEAR(first / cruise, 0.3, 0.05);
    // And it matters: a constant-speed y would be off by millimetres mid-scan.
    const double uniform_y = got.row_info[0].y_mm + 250 * scan.recording.scan.y_spacing_mm;
    EXPECT_GT(std::abs(got.row_info[250].y_mm - uniform_y), 1.0);
}

}  // namespace
}  // namespace pickcell::test
