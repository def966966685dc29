// A known scan served by the simulated camera comes back through GigE Vision unchanged:
// raw values exact, z within quantisation of the true surface, y exact under a speed ramp.
#include "acquisition/profile_camera.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/acquisition/camera_fixture.h"

namespace pickcell::test {
namespace {

void expectSameScan(const Recording& want, const Recording& got, int col0 = 0) {
    ASSERT_EQ(got.rows, want.rows);
    ASSERT_EQ(got.row_info.size(), want.row_info.size());
    for (int r = 0; r < got.rows; ++r) {
        for (int c = 0; c < got.cols; ++c) {
            ASSERT_EQ(got.raw[static_cast<std::size_t>(r) * got.cols + c],
                      want.raw[static_cast<std::size_t>(r) * want.cols + col0 + c])
                << "row " << r << " col " << c;
        }
        EXPECT_EQ(got.row_info[r].encoder, want.row_info[r].encoder) << "row " << r;
        EXPECT_NEAR(got.row_info[r].timestamp_s, want.row_info[r].timestamp_s, 1e-6);
        EXPECT_NEAR(got.row_info[r].y_mm, want.row_info[r].y_mm, 1e-9) << "row " << r;
    }
}

// The map the camera builds block by block is the map of its recording, to the bit.
void expectMapOfRecording(const ScanResult& scan) {
    const RangeMap want = toRangeMap(scan.recording);
    EXPECT_TRUE(identical(scan.map, want));
    EXPECT_EQ(scan.map.grid.x_origin_mm, want.grid.x_origin_mm);
    EXPECT_EQ(scan.map.grid.x_spacing_mm, want.grid.x_spacing_mm);
    EXPECT_EQ(scan.map.grid.y_origin_mm, want.grid.y_origin_mm);
    EXPECT_EQ(scan.map.grid.y_spacing_mm, want.grid.y_spacing_mm);
}

TEST_F(CameraTest, ScanEqualsServedSceneUnderSpeedRamp) {
    serve(spec_);
    ProfileCamera cam(clientParamsFor(spec_));
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    const Recording want = syntheticScan(spec_);
    expectSameScan(want, scan.recording);
    EXPECT_EQ(scan.stats.blocks, 4);  // 1000 profiles in blocks of 256: the last one short
    // The stream's socket buffer takes effect on the first frame, so that frame can arrive
    // incomplete (docs gige.md); the camera must then re-request the scan, and hand on only a
    // complete one: every damaged buffer costs exactly one more attempt.
    EXPECT_LE(scan.stats.incomplete_buffers, scan.stats.attempts - 1);

    // The calibrated map: z within half a quantisation step of the true surface, x from
    // the column, y from the encoder (rows are not evenly spaced during the ramps).
    expectMapOfRecording(scan);
    const RangeMap& map = scan.map;
    int valid = 0;
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const Point3f& p = map.at(r, c);
            ASSERT_EQ(p.valid(), !syntheticShadow(spec_, r, c)) << r << "," << c;
            if (!p.valid()) continue;
            ++valid;
            EXPECT_NEAR(p.z, syntheticHeight(r, c), spec_.z_scale_mm / 2 + 1e-4);
            EXPECT_NEAR(p.x, spec_.x_offset_mm + spec_.x_scale_mm * c, 1e-4);
            EXPECT_NEAR(p.y, want.row_info[r].y_mm, 1e-4);
        }
    }
    EXPECT_GT(valid, map.rows() * map.cols() * 9 / 10);
    const double first_step = map.row_info[1].y_mm - map.row_info[0].y_mm;
    const double mid_step = map.row_info[501].y_mm - map.row_info[500].y_mm;
    EXPECT_LT(first_step, 0.2 * mid_step);  // the ramp really is in the data
}

TEST_F(CameraTest, FreeRunningScansFollowEachOtherComplete) {
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.trigger = "free";
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    for (int i = 0; i < 3; ++i) {
        const ScanResult scan = cam.grabScan();
        ASSERT_TRUE(scan.ok()) << scan.message;
        expectSameScan(syntheticScan(spec_), scan.recording);
        expectMapOfRecording(scan);
    }
}

TEST_F(CameraTest, RoiAndScanLengthCropTheScan) {
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.roi_offset = 100;
    a.roi_width = 300;
    a.profiles_per_scan = 600;
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    EXPECT_EQ(scan.recording.cols, 300);
    Recording want = syntheticScan(spec_);
    want.rows = 600;
    want.row_info.resize(600);
    expectSameScan(want, scan.recording, 100);
    expectMapOfRecording(scan);
    EXPECT_NEAR(scan.map.grid.x_origin_mm, spec_.x_offset_mm + 100 * spec_.x_scale_mm, 1e-9);
}

TEST_F(CameraTest, RecordingThenLoadingGivesIdenticalMaps) {
    serve(spec_);
    ProfileCamera cam(clientParamsFor(spec_));
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("pickcell-acq-" + std::to_string(getpid())))
            .string();
    saveRecording(scan.recording, dir);
    const Recording loaded = loadRecording(dir);
    std::filesystem::remove_all(dir);
    EXPECT_TRUE(identical(toRangeMap(scan.recording), toRangeMap(loaded)));
    EXPECT_EQ(loaded.camera.serial, "SIM0001");
}

TEST_F(CameraTest, IdentityAndScan3dFeaturesAreRead) {
    SimCameraParams p = serverParamsFor(spec_);
    p.vendor = "Acme Optics";
    p.model = "Ranger3-Sim";
    p.serial = "R3X42";
    p.firmware = "3.1.4";
    serve(spec_, p);
    AcquisitionParams a = clientParamsFor(spec_);
    a.serial = "R3X42";
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    EXPECT_EQ(cam.identity().vendor, "Acme Optics");
    EXPECT_EQ(cam.identity().model, "Ranger3-Sim");
    EXPECT_EQ(cam.identity().serial, "R3X42");
    EXPECT_EQ(cam.identity().firmware, "3.1.4");
    EXPECT_DOUBLE_EQ(cam.scan3d().coordinate_c.scale, spec_.z_scale_mm);
    EXPECT_DOUBLE_EQ(cam.scan3d().coordinate_a.offset, spec_.x_offset_mm);
    EXPECT_DOUBLE_EQ(cam.scan3d().encoder_resolution_mm, spec_.encoder_resolution_mm);
    EXPECT_DOUBLE_EQ(cam.scan3d().stage_y_origin_mm, spec_.y_origin_mm);
    EXPECT_EQ(cam.scan3d().distance_unit, "Millimeter");
    EXPECT_TRUE(cam.scan3d().invalid_data_flag);
    EXPECT_EQ(cam.scan3d().sensor_width, spec_.cols);
}

TEST_F(CameraTest, ConstantSpeedModelUsesTimestamps) {
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.y_source = "constant";
    a.stage_speed_mm_s = 250.0;
    a.y_offset_mm = -3.0;
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    for (int r = 0; r < scan.recording.rows; r += 37) {
        EXPECT_NEAR(scan.recording.row_info[r].y_mm,
                    spec_.y_origin_mm - 3.0 + 250.0 * r / spec_.profile_rate_hz, 1e-6);
    }
    expectMapOfRecording(scan);  // y of later blocks depends on row 0's time: still exact
}

// A per-sensor-column z correction from acquisition.column_correction_file shifts z of
// every cell of that column in the map, with an ROI, and leaves x, y and the raw data alone.
TEST_F(CameraTest, ColumnCorrectionShiftsZPerSensorColumn) {
    const std::string file = testing::TempDir() + "pickcell-dz-" + std::to_string(getpid());
    {
        std::ofstream out(file);
        out << "# dz per sensor column, mm\n";
        for (int c = 0; c < spec_.cols; ++c) out << 0.001 * (c % 50) - 0.02 << "\n";
    }
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.roi_offset = 100;
    a.roi_width = 300;
    a.column_correction_file = file;
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult scan = cam.grabScan();
    ASSERT_TRUE(scan.ok()) << scan.message;
    // The recording carries the table: it rebuilds the camera's map bit for bit, also
    // after a round trip through its files; without the table it is the plain map.
    expectMapOfRecording(scan);
    const std::string dir = file + "-recording";
    saveRecording(scan.recording, dir);
    EXPECT_TRUE(identical(toRangeMap(loadRecording(dir)), scan.map));
    std::filesystem::remove_all(dir);
    Recording bare = scan.recording;
    bare.sensor_to_world.z_column_offset_mm.clear();
    const RangeMap plain = toRangeMap(bare);
    int shifted = 0;
    for (int r = 0; r < plain.rows(); ++r) {
        for (int c = 0; c < plain.cols(); ++c) {
            const Point3f &p = scan.map.at(r, c), &q = plain.at(r, c);
            ASSERT_EQ(p.valid(), q.valid());
            if (!p.valid()) continue;
            const double dz = 0.001 * ((100 + c) % 50) - 0.02;
            ASSERT_NEAR(p.z - q.z, dz, 1e-5) << r << "," << c;
            ASSERT_EQ(p.x, q.x);
            ASSERT_EQ(p.y, q.y);
            shifted += dz != 0.0;
        }
    }
    EXPECT_GT(shifted, plain.rows() * plain.cols() / 2);
    std::filesystem::remove(file);
}

TEST_F(CameraTest, ColumnCorrectionOfAnotherSensorIsNamed) {
    const std::string file = testing::TempDir() + "pickcell-dz-short-" + std::to_string(getpid());
    std::ofstream(file) << "0.01\n0.02\n";
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.column_correction_file = file;
    CameraStatus s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, CameraStatus::Code::kBadConfig);
    EXPECT_NE(s.message.find("holds 2 column offsets, but the sensor of camera at 127.0.0.1 "
                             "has 640 columns"),
              std::string::npos)
        << s.message;
    std::filesystem::remove(file);

    a.column_correction_file = file + ".missing";
    s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, CameraStatus::Code::kBadConfig);
    EXPECT_NE(s.message.find("column_correction_file"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find(".missing: cannot open"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace pickcell::test
