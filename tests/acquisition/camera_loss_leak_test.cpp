// The camera vanishes in the middle of a scan: every Aravis object and scan buffer of the
// lost connection is released. Run by ctest under valgrind (CMakeLists.txt): the process
// fails on any "definitely lost" block. Timing bounds are camera_failure_test's job; under
// valgrind everything is 20-50x slower, so this test asserts the outcome only.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "acquisition/camera_reaper.h"
#include "tests/acquisition/camera_fixture.h"

namespace pickcell::test {
namespace {

TEST_F(CameraTest, CameraKilledMidScanReleasesEverything) {
    spec_.rows = 2048;  // 8 blocks of 256 at 2 kHz: a 1 s scan, long even under valgrind
    spec_.cols = 320;
    spec_.profile_rate_hz = 2000.0;
    serve(spec_);
    AcquisitionParams a = clientParamsFor(spec_);
    a.scan_attempts = 4;  // valgrind serialises threads: a first block may come incomplete
    {
        ProfileCamera cam(a);
        ASSERT_TRUE(cam.open().ok()) << cam.status().message;
        const ScanResult first = cam.grabScan();
        ASSERT_TRUE(first.ok()) << first.message;  // a complete scan's buffers exist too

        std::thread killer([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(400));
            server_.reset();
        });
        const ScanResult r = cam.grabScan();
        killer.join();
        EXPECT_EQ(r.status, ScanResult::Status::kCameraLost) << r.message;
        EXPECT_TRUE(r.map.empty());
        EXPECT_TRUE(r.recording.raw.empty());
    }  // ~ProfileCamera: the dead camera goes to the reaper
    // Its teardown waits for Aravis' GVCP and heartbeat timeouts; the process must not
    // exit before it ends, or the reaper's objects would count as leaked.
    EXPECT_TRUE(waitForReapedCameras(std::chrono::seconds(90)));
}

}  // namespace
}  // namespace pickcell::test
