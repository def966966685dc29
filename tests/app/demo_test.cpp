// `pickcell demo` end to end, as `make demo` runs it: simulated bin, GigE
// Vision scan on loopback (this process's own network namespace, netns_main),
// segmentation, matching, picks checked against the ground truth by the demo
// itself (exit 1 on any false pick). Here the test re-checks the result files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

struct DemoRun {
    int exit_code = -1;
    std::string output;
};

DemoRun run(const std::string& args) {
    const std::string cmd = std::string(PICKCELL_BINARY) + " " + args + " 2>&1";
    DemoRun r;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
    const int status = ::pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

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

TEST_F(Demo, DefaultSceneThroughGigEVisionHasOnlyTruePicks) {
    const fs::path out = dir_ / "a";
    expectSafePicks(out, run("demo --out " + out.string()));
    EXPECT_TRUE(fs::exists(out / "templates" / "templates.yaml"));
}

TEST_F(Demo, AnotherSeedReusesTheTemplateDatabase) {
    const fs::path out = dir_ / "a";  // same folder: the template database is loaded
    const DemoRun r = run("demo --seed 3 --parts 12 --out " + out.string());
    expectSafePicks(out, r);
}

}  // namespace
