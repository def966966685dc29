// Process level: the camera runs as its own process (READY line, clean SIGTERM stop), and
// Aravis' own arv-tool-0.8 reads its Scan3d features over GigE Vision.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <string>

#include "tests/run_pickcell.h"
#include "tests/served_process.h"

namespace {

class ServedCamera : public testing::Test {
  protected:
    pickcell::testing::ServedProcess camera_{{SIMCAM_SERVE_HELPER, "300", "320", "ARVTOOL1"}};
};

TEST_F(ServedCamera, PrintsReadyAndStopsCleanlyOnSigterm) {
    EXPECT_EQ(camera_.firstLine(), "READY 127.0.0.1 ARVTOOL1\n");
    const int status = camera_.terminate();
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(ServedCamera, ArvToolReadsTheScan3dFeatures) {
    const std::string out = pickcell::testing::runCommand(
        "arv-tool-0.8 -a 127.0.0.1 control DeviceModelName DeviceSerialNumber PixelFormat "
            "Scan3dDistanceUnit Scan3dCoordinateSelector=CoordinateC Scan3dCoordinateScale "
            "Scan3dInvalidDataValue EncoderResolution")
                                 .output;
    EXPECT_NE(out.find("DeviceModelName = SimRanger3"), std::string::npos) << out;
    EXPECT_NE(out.find("DeviceSerialNumber = ARVTOOL1"), std::string::npos) << out;
    EXPECT_NE(out.find("PixelFormat = Coord3D_C16"), std::string::npos) << out;
    EXPECT_NE(out.find("Scan3dDistanceUnit = Millimeter"), std::string::npos) << out;
    EXPECT_NE(out.find("Scan3dCoordinateScale = 0.0625"), std::string::npos) << out;
    EXPECT_NE(out.find("EncoderResolution = 0.005"), std::string::npos) << out;
}

}  // namespace
