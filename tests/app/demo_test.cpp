// `pickcell demo` end to end, as `make demo` runs it: simulated bin, GigE
// Vision scan on loopback (this process's own network namespace, netns_main),
// segmentation, matching, picks checked against the ground truth by the demo
// itself (exit 1 on any false pick). Here the test re-checks the result files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/run_pickcell.h"

namespace fs = std::filesystem;

namespace {

using DemoRun = pickcell::testing::PickcellRun;

DemoRun run(const std::string& args) { return pickcell::testing::runPickcell(args); }

class Demo : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = fs::temp_directory_path() / ("pickcell-demo-" + std::to_string(::getpid()));
        fs::remove_all(dir_);
    }
    static void TearDownTestSuite() { fs::remove_all(dir_); }
    static fs::path dir_;
};
fs::path Demo::dir_;

void expectSafePicks(const fs::path& out, const DemoRun& r) {
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(", 0 false;"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("scan over GigE Vision: 1280 x 1280"), std::string::npos) << r.output;
    std::ifstream in(out / "result.json");
    const nlohmann::json result = nlohmann::json::parse(in);
    EXPECT_TRUE(result["ok"].get<bool>());
    ASSERT_GE(result["picks"].size(), 3u) << result.dump(1);
    // No pick on a cluster the selection marked as occluded.
    for (const auto& pick : result["picks"]) {
        const int k = pick["cluster"];
        EXPECT_TRUE(result["clusters"][k]["selected"].get<bool>());
        EXPECT_GE(pick["overlap_percent"].get<double>(), 70.0);
    }
    EXPECT_TRUE(fs::exists(out / "overlay.png"));
    EXPECT_TRUE(fs::exists(out / "clusters.ply"));
    EXPECT_TRUE(fs::exists(out / "recording" / "recording.yaml"));
    EXPECT_TRUE(fs::exists(out / "recording" / "truth.yaml"));
}

// Two scenes in one process: the first run authors the template database,
// the second (another seed, more parts) loads it unchanged.
TEST_F(Demo, ScenesThroughGigEVisionHaveOnlyTruePicks) {
    const fs::path out = dir_ / "a";
    expectSafePicks(out, run("demo --out " + out.string()));
    const fs::path index = out / "templates" / "templates.yaml";
    ASSERT_TRUE(fs::exists(index));
    const auto authored = fs::last_write_time(index);
    expectSafePicks(out, run("demo --seed 3 --parts 12 --out " + out.string()));
    EXPECT_EQ(fs::last_write_time(index), authored);
}

}  // namespace
