// Every expected camera failure comes back as a status with a message naming the problem,
// within its time bound, and the camera object stays usable for a reconnect.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "acquisition/camera_reaper.h"
#include "tests/acquisition/camera_fixture.h"

namespace pickcell::test {
namespace {

using Clock = std::chrono::steady_clock;
using Code = CameraStatus::Code;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

TEST_F(CameraTest, NoCameraAtTheAddressIsNamed) {
    ProfileCamera cam(clientParamsFor(spec_));
    const auto t0 = Clock::now();
    const CameraStatus s = cam.open();
    EXPECT_EQ(s.code, Code::kNotFound) << s.message;
    EXPECT_TRUE(contains(s.message, "no GigE Vision camera answers at 127.0.0.1")) << s.message;
    EXPECT_LT(secondsSince(t0), 5.0);
    EXPECT_EQ(cam.grabScan().status, ScanResult::Status::kNotOpen);
}

TEST_F(CameraTest, ForeignControllerIsNamed) {
    serve(spec_);
    ProfileCamera first(clientParamsFor(spec_));
    ASSERT_TRUE(first.open().ok()) << first.status().message;
    ProfileCamera second(clientParamsFor(spec_));
    const CameraStatus s = second.open();
    EXPECT_EQ(s.code, Code::kNotController) << s.message;
    EXPECT_TRUE(contains(s.message, "controlled by another client")) << s.message;
    first.close();  // control is free at once after a clean close
    ASSERT_TRUE(second.open().ok()) << second.status().message;
    EXPECT_TRUE(second.grabScan().ok());
}

TEST_F(CameraTest, BadConfigIsNamed) {
    AcquisitionParams a = clientParamsFor(spec_);
    a.exposure_us = 80.0;  // one profile lasts 50 us at 20 kHz
    CameraStatus s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kBadConfig);
    EXPECT_TRUE(contains(s.message, "'exposure_us'")) << s.message;

    a = clientParamsFor(spec_);
    a.address = "camera.local";  // would need name lookup or discovery
    s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kBadConfig);
    EXPECT_TRUE(contains(s.message, "not an IPv4 address")) << s.message;

    a = clientParamsFor(spec_);
    a.packet_size = 100;
    s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kBadConfig);
    EXPECT_TRUE(contains(s.message, "'packet_size'")) << s.message;
}

TEST_F(CameraTest, WrongPixelFormatIsNamed) {
    SimCameraParams p = serverParamsFor(spec_);
    p.offer_coord3d = false;  // a 2D camera
    serve(spec_, p);
    ProfileCamera cam(clientParamsFor(spec_));
    const CameraStatus s = cam.open();
    EXPECT_EQ(s.code, Code::kWrongCamera) << s.message;
    EXPECT_TRUE(contains(s.message, "Coord3D_C16")) << s.message;
    EXPECT_TRUE(contains(s.message, "offers: Mono16")) << s.message;
}

TEST_F(CameraTest, WrongSerialIsNamed) {
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.serial = "OTHER1";
    const CameraStatus s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kWrongCamera);
    EXPECT_TRUE(contains(s.message, "has serial 'SIM0001', expected 'OTHER1'")) << s.message;
}

TEST_F(CameraTest, RejectedRoiIsNamed) {
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.roi_offset = 500;
    a.roi_width = 300;  // 800 > 640 columns
    CameraStatus s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kRejected);
    EXPECT_TRUE(contains(s.message, "ROI rejected")) << s.message;

    a = clientParamsFor(spec_);
    a.profiles_per_block = 4096;
    s = ProfileCamera(a).open();
    EXPECT_EQ(s.code, Code::kRejected);
    EXPECT_TRUE(contains(s.message, "profiles_per_block")) << s.message;
}

// The camera vanishes in the middle of a scan: the grab fails within 2 s, nothing hangs,
// and the same object reconnects once a camera is back.
TEST_F(CameraTest, CameraKilledMidScanFailsWithinBoundThenReconnects) {
    spec_.rows = 4000;  // 16 blocks of 256 at 5 kHz: a 0.8 s scan
    spec_.profile_rate_hz = 5000.0;
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    ASSERT_TRUE(cam.grabScan().ok());

    Clock::time_point killed;
    std::thread killer([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        server_.reset();
        killed = Clock::now();
    });
    const ScanResult r = cam.grabScan();
    const Clock::time_point returned = Clock::now();
    killer.join();
    EXPECT_EQ(r.status, ScanResult::Status::kCameraLost) << r.message;
    EXPECT_TRUE(contains(r.message, "it is gone")) << r.message;
    std::printf("lost after %d blocks, %d timeouts: %s\n", r.stats.blocks, r.stats.timeouts,
                r.message.c_str());
    EXPECT_TRUE(r.recording.raw.empty());  // no partial map handed on
    EXPECT_LT(std::chrono::duration<double>(returned - killed).count(), 2.0);
    EXPECT_FALSE(cam.isOpen());

    serve(spec_);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    const ScanResult again = cam.grabScan();
    // The first frames after a (re)connect are the ones a loaded machine loses
    // (gige.md); the attempts are what absorbs that, so a test machine busy with
    // parallel builds gets the cell's default plus one.
    EXPECT_TRUE(again.ok() || cam.grabScan().ok()) << again.message;
    cam.close();

    // The dead camera's teardown runs in the background; measure it (gige.md: ~20 s).
    const auto t0 = Clock::now();
    EXPECT_TRUE(waitForReapedCameras(std::chrono::seconds(40)));
    std::printf("teardown of the dead camera finished %.1f s after the reconnect\n",
                secondsSince(t0));
}

// Same with a camera process killed by SIGKILL (no clean shutdown of any kind).
TEST_F(CameraTest, CameraProcessKilledMidScanFailsWithinBound) {
    int pipe_fd[2];
    ASSERT_EQ(pipe(pipe_fd), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        dup2(pipe_fd[1], STDOUT_FILENO);
        close(pipe_fd[0]);
        execl(SIMCAM_SERVE_HELPER, SIMCAM_SERVE_HELPER, "4000", "640", nullptr);
        _exit(127);
    }
    close(pipe_fd[1]);
    FILE* out = fdopen(pipe_fd[0], "r");
    char line[128] = {0};
    ASSERT_NE(fgets(line, sizeof line, out), nullptr);
    EXPECT_EQ(std::string(line).rfind("READY 127.0.0.1", 0), 0u) << line;

    spec_.rows = 4000;
    AcquisitionParams a = clientParamsFor(spec_);
    a.profile_rate_hz = 5000.0;  // the helper's line rate is what the client sets
    ProfileCamera cam(a);
    ASSERT_TRUE(cam.open().ok()) << cam.status().message;
    ASSERT_TRUE(cam.grabScan().ok());
    Clock::time_point killed;
    std::thread killer([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        kill(pid, SIGKILL);
        killed = Clock::now();
    });
    const ScanResult r = cam.grabScan();
    const Clock::time_point returned = Clock::now();
    killer.join();
    waitpid(pid, nullptr, 0);
    fclose(out);
    EXPECT_EQ(r.status, ScanResult::Status::kCameraLost) << r.message;
    EXPECT_LT(std::chrono::duration<double>(returned - killed).count(), 2.0);
}

}  // namespace
}  // namespace pickcell::test
