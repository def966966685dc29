// Process level: the camera runs as its own process (READY line, clean SIGTERM stop), and
// Aravis' own arv-tool-0.8 reads its Scan3d features over GigE Vision.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

std::string run(const std::string& command) {
    std::string out;
    FILE* p = popen(command.c_str(), "r");
    if (!p) return out;
    std::array<char, 256> buf;
    while (fgets(buf.data(), buf.size(), p)) out += buf.data();
    pclose(p);
    return out;
}

class ServedCamera : public testing::Test {
  protected:
    void SetUp() override {
        int fd[2];
        ASSERT_EQ(pipe(fd), 0);
        pid_ = fork();
        ASSERT_GE(pid_, 0);
        if (pid_ == 0) {
            dup2(fd[1], STDOUT_FILENO);
            close(fd[0]);
            execl(SIMCAM_SERVE_HELPER, SIMCAM_SERVE_HELPER, "300", "320", "ARVTOOL1", nullptr);
            _exit(127);
        }
        close(fd[1]);
        out_ = fdopen(fd[0], "r");
        char line[128] = {0};
        ASSERT_NE(fgets(line, sizeof line, out_), nullptr);
        ready_ = line;
    }
    void TearDown() override {
        if (pid_ > 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
        if (out_) fclose(out_);
    }
    pid_t pid_ = -1;
    FILE* out_ = nullptr;
    std::string ready_;
};

TEST_F(ServedCamera, PrintsReadyAndStopsCleanlyOnSigterm) {
    EXPECT_EQ(ready_, "READY 127.0.0.1 ARVTOOL1\n");
    ASSERT_EQ(kill(pid_, SIGTERM), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid_, &status, 0), pid_);
    pid_ = -1;
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(ServedCamera, ArvToolReadsTheScan3dFeatures) {
    const std::string out =
        run("arv-tool-0.8 -a 127.0.0.1 control DeviceModelName DeviceSerialNumber PixelFormat "
            "Scan3dDistanceUnit Scan3dCoordinateSelector=CoordinateC Scan3dCoordinateScale "
            "Scan3dInvalidDataValue EncoderResolution 2>&1");
    EXPECT_NE(out.find("DeviceModelName = SimRanger3"), std::string::npos) << out;
    EXPECT_NE(out.find("DeviceSerialNumber = ARVTOOL1"), std::string::npos) << out;
    EXPECT_NE(out.find("PixelFormat = Coord3D_C16"), std::string::npos) << out;
    EXPECT_NE(out.find("Scan3dDistanceUnit = Millimeter"), std::string::npos) << out;
    EXPECT_NE(out.find("Scan3dCoordinateScale = 0.0625"), std::string::npos) << out;
    EXPECT_NE(out.find("EncoderResolution = 0.005"), std::string::npos) << out;
}

}  // namespace
