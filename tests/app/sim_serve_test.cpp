// `pickcell sim serve` as a process, in this test's own network namespace
// (netns_main): READY line, Aravis' arv-tool-0.8 and `pickcell scan` as
// clients, the scanned recording equal to `pickcell sim render` of the same
// scene, and a clean stop on SIGTERM.
#include <gtest/gtest.h>

#include <cmath>

#include "core/recording.h"
#include "tests/run_pickcell.h"
#include "tests/served_process.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

class SimServe : public testing::TempDirTest {};

TEST_F(SimServe, ClientsScanTheSimulatedSceneThenSigtermStopsIt) {
    testing::ServedProcess camera({PICKCELL_BINARY, "-q", "sim", "serve", "--seed", "2", "--parts",
                                   "3", "--serial", "SERVE1"});
    ASSERT_EQ(camera.firstLine(), "READY 127.0.0.1 SERVE1\n");

    const testing::PickcellRun arv = testing::runCommand(
        "arv-tool-0.8 -a 127.0.0.1 control DeviceSerialNumber PixelFormat "
        "Scan3dCoordinateSelector=CoordinateC Scan3dCoordinateScale");
    EXPECT_NE(arv.output.find("DeviceSerialNumber = SERVE1"), std::string::npos) << arv.output;
    EXPECT_NE(arv.output.find("PixelFormat = Coord3D_C16"), std::string::npos) << arv.output;
    EXPECT_NE(arv.output.find("Scan3dCoordinateScale = 0.06"), std::string::npos) << arv.output;

    write("cell.yaml",
          "acquisition:\n  profiles_per_scan: 1280\n  profile_rate_hz: 20000\n"
          "  exposure_us: 40\n");
    const testing::PickcellRun scan = testing::runPickcell(
        "scan --camera 127.0.0.1 --config " + path("cell.yaml") + " --out " + path("scan"));
    ASSERT_EQ(scan.exit_code, 0) << scan.output;
    const testing::PickcellRun render =
        testing::runPickcell("sim render --seed 2 --parts 3 --out " + path("render"));
    ASSERT_EQ(render.exit_code, 0) << render.output;

    const Recording got = loadRecording(path("scan"));
    const Recording want = loadRecording(path("render"));
    EXPECT_EQ(got.camera.serial, "SERVE1");
    ASSERT_EQ(got.rows, want.rows);
    ASSERT_EQ(got.cols, want.cols);
    EXPECT_EQ(got.raw, want.raw);  // the camera sends the raw values as rendered
    double worst_y = 0.0;
    for (int r = 0; r < got.rows; ++r) {
        worst_y = std::max(worst_y, std::abs(got.row_info[r].y_mm - want.row_info[r].y_mm));
    }
    EXPECT_LT(worst_y, 0.0026);  // y rebuilt from encoder counts of 0.005 mm

    const int status = camera.terminate();
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace pickcell
