// `pickcell serve --camera` when the camera dies mid-cycle: the camera is a
// `pickcell sim serve` process (this test's network namespace, netns_main)
// that the test kills during a TRIGGER's scan. The robot must get an error
// reply within the acquisition bound, the server must stay up, and the next
// TRIGGER after the camera is back must give a result again.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "tests/app/line_client.h"
#include "tests/app/taught_cell.h"
#include "tests/served_process.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class ServeCameraLoss : public testing::TempDirTest {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        ASSERT_EQ(testing::teachCell(dir_.string()), "");
        // A slow scan (1280 profiles at 2 kHz: 0.64 s in 10 blocks of 64 ms), so
        // that the camera can be killed while blocks are on their way.
        write("cell.yaml",
              "acquisition:\n  profiles_per_scan: 1280\n  profile_rate_hz: 2000\n"
              "  profiles_per_block: 128\n  exposure_us: 40\n");
    }
    std::vector<std::string> camera() const {
        return {PICKCELL_BINARY, "-q", "sim", "serve", "--seed", "2", "--parts", "3"};
    }
};

TEST_F(ServeCameraLoss, ErrorReplyWithinTheBoundThenRecovery) {
    auto cam = std::make_unique<testing::ServedProcess>(camera());
    ASSERT_EQ(cam->firstLine().rfind("READY", 0), 0u);
    testing::ServedProcess serve({PICKCELL_BINARY, "-q", "serve", "--camera", "127.0.0.1",
                                  "--config", path("cell.yaml"), "--templates", path("db"),
                                  "--plate", path("plate.yaml"), "--port", "0", "--out",
                                  path("out")});
    ASSERT_EQ(serve.firstLine().rfind("READY 127.0.0.1:", 0), 0u) << serve.firstLine();
    testing::Client robot(testing::readyPort(serve.firstLine()));
    ASSERT_TRUE(robot.connected());

    // A normal cycle first: the camera is open and streaming.
    nlohmann::json r = nlohmann::json::parse(robot.ask("TRIGGER", 20000ms));
    ASSERT_EQ(r["reply"], "picks") << r.dump();

    // Killed a quarter of a second into the next scan.
    robot.sendRaw("TRIGGER\n");
    std::this_thread::sleep_for(250ms);
    const auto killed = Clock::now();
    cam.reset();  // SIGKILL: the camera vanishes without a word
    const std::string lost = robot.line(10000ms);
    const double reply_s = std::chrono::duration<double>(Clock::now() - killed).count();
    ASSERT_FALSE(lost.empty()) << "no reply after the camera was killed";
    r = nlohmann::json::parse(lost);
    EXPECT_EQ(r["reply"], "error") << lost;
    EXPECT_EQ(r["code"], "CYCLE") << lost;
    EXPECT_NE(r["message"].get<std::string>().find("127.0.0.1"), std::string::npos) << lost;
    // The acquisition bound: max_timeouts (3) waits of block_timeout_ms (500)
    // plus one block period (64 ms) each, after the last block; plus slack
    // for a loaded machine.
    constexpr double kBoundS = 3 * (0.5 + 0.064);
    EXPECT_LT(reply_s, kBoundS + 0.8) << lost;
    std::printf("error reply %.2f s after the camera was killed: %s\n", reply_s, lost.c_str());

    // The server is up and says what went wrong; no camera, no result.
    EXPECT_EQ(robot.askJson("PING")["detail"], "PONG");
    EXPECT_EQ(robot.askJson("STATUS")["last_error"], r["message"]);
    r = nlohmann::json::parse(robot.ask("TRIGGER", 20000ms));
    EXPECT_EQ(r["reply"], "error") << r.dump();

    // The camera comes back: the next TRIGGER reconnects and scans.
    cam = std::make_unique<testing::ServedProcess>(camera());
    ASSERT_EQ(cam->firstLine().rfind("READY", 0), 0u);
    r = nlohmann::json::parse(robot.ask("TRIGGER", 20000ms));
    EXPECT_EQ(r["reply"], "picks") << r.dump();

    const int status = serve.terminate();
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace pickcell
