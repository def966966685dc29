// The simulated camera server: fast start/stop, clean state, clear refusals.
#include "simcam/sim_camera_server.h"

#include <gtest/gtest.h>

#include <chrono>

#include "core/error.h"
#include "simcam/serve.h"
#include "tests/acquisition/synthetic_scan.h"

namespace pickcell {
namespace {

using Clock = std::chrono::steady_clock;

ScanSource oneScan() { return recordingSource({test::syntheticScan({})}, false); }

SimCameraParams params() { return simCameraParamsFor(test::syntheticScan({})); }

TEST(SimCameraServer, StartsAndStopsInMilliseconds) {
    for (int i = 0; i < 5; ++i) {
        const auto t0 = Clock::now();
        {
            SimCameraServer server(params(), oneScan());
            EXPECT_EQ(server.scansServed(), 0);
        }
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        EXPECT_LT(ms, 500.0) << "start + stop took " << ms << " ms";
    }
}

TEST(SimCameraServer, SecondCameraOnTheSameAddressIsRefused) {
    SimCameraServer first(params(), oneScan());
    try {
        SimCameraServer second(params(), oneScan());
        FAIL() << "a second camera on 127.0.0.1:3956 was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("already in use"), std::string::npos) << e.what();
    }
}

TEST(SimCameraServer, InvalidParametersAreRefused) {
    SimCameraParams p = params();
    p.serial = "A-SERIAL-FAR-TOO-LONG";
    EXPECT_THROW(SimCameraServer(p, oneScan()), Error);
    p = params();
    p.default_profiles_per_block = 5000;  // more than the block-info ring holds
    std::string error;
    EXPECT_FALSE(p.isValid(&error));
    EXPECT_NE(error.find("default_profiles_per_block"), std::string::npos);
    EXPECT_THROW(SimCameraServer(params(), ScanSource{}), Error);
}

TEST(SimCameraServer, RecordingSourceCyclesOrEnds) {
    Recording a = test::syntheticScan({});
    Recording b = a;
    b.raw[0] = 7;
    ScanSource once = recordingSource({a, b}, false);
    EXPECT_EQ(once()->raw[0], a.raw[0]);
    EXPECT_EQ(once()->raw[0], 7);
    EXPECT_FALSE(once().has_value());
    ScanSource cycle = recordingSource({a, b}, true);
    cycle();
    cycle();
    EXPECT_EQ(cycle()->raw[0], a.raw[0]);
    EXPECT_THROW(recordingSource({}), Error);
}

}  // namespace
}  // namespace pickcell
