// The pickcell executable as a user runs it: exit codes, messages, files.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/cloud_io.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

const std::string kData = PICKCELL_SHARED_DATA;

struct CliRun {
    int exit_code = -1;
    std::string output;  // stdout and stderr
};

CliRun pickcell(const std::string& args) {
    const std::string cmd = std::string(PICKCELL_BINARY) + " " + args + " 2>&1";
    CliRun run;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return run;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), pipe)) run.output += buf.data();
    const int status = ::pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

class Cli : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("pickcell-cli-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

TEST_F(Cli, ExportsARealPcdToPly) {
    const CliRun r = pickcell("export " + kData + "/pcl_milk/milk_cartoon_all_small_clorox.pcd --unit m -o " +
                           path("milk.ply"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    ASSERT_EQ(pcl::io::loadPLYFile(path("milk.ply"), cloud), 0);
    const RangeMap map =
        loadOrganisedPcd(kData + "/pcl_milk/milk_cartoon_all_small_clorox.pcd", 1000.0);
    EXPECT_EQ(cloud.size(), countValid(map));
    EXPECT_GT(cloud[0].z, 500.0f);  // millimetres, not metres
}

TEST_F(Cli, ExportsARecordingAndASickHeightMap) {
    const CliRun sim = pickcell("sim render --seed 3 --parts 2 --profiles 200 --columns 300 --out " +
                                path("rec"));
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const CliRun a = pickcell("export " + path("rec") + " -o " + path("rec.pcd"));
    ASSERT_EQ(a.exit_code, 0) << a.output;
    EXPECT_EQ(loadOrganisedPcd(path("rec.pcd")).cols(), 300);
    EXPECT_EQ(loadOrganisedPcd(path("rec.pcd")).rows(), 200);
    const CliRun b = pickcell("export " + kData + "/sick_blob_features/image.json -o " + path("b.ply"));
    ASSERT_EQ(b.exit_code, 0) << b.output;
    EXPECT_NE(b.output.find("464786 valid points"), std::string::npos) << b.output;
}

TEST_F(Cli, BadInputGivesAClearMessageAndExitCode) {
    std::ofstream(path("broken.pcd")) << "not a pcd";
    const CliRun r = pickcell("export " + path("broken.pcd") + " -o " + path("x.ply"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("broken.pcd: not a readable PCD"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(path("x.ply")));

    const CliRun wrong_out = pickcell("export " + kData + "/sick_blob_features/image.json -o " +
                                   path("x.txt"));
    EXPECT_EQ(wrong_out.exit_code, 2);
    EXPECT_NE(wrong_out.output.find(".ply or .pcd"), std::string::npos);

    const CliRun no_scale = pickcell("export " + path("h.png") + " -o " + path("x.ply"));
    EXPECT_EQ(no_scale.exit_code, 2) << no_scale.output;
}

TEST_F(Cli, ConfigCheckAndDefaults) {
    const CliRun d = pickcell("config --print-defaults");
    ASSERT_EQ(d.exit_code, 0);
    std::ofstream(path("cell.yaml")) << d.output;
    EXPECT_EQ(pickcell("config --check " + path("cell.yaml")).exit_code, 0);
    std::ofstream(path("bad.yaml")) << "filter:\n  alpha: -3\n";
    const CliRun bad = pickcell("config --check " + path("bad.yaml"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.output.find("'filter.alpha' = -3 is outside"), std::string::npos) << bad.output;
}

TEST_F(Cli, UnknownCommandAndOptionAreUsageErrors) {
    EXPECT_EQ(pickcell("frobnicate").exit_code, 2);
    EXPECT_EQ(pickcell("export --no-such-option").exit_code, 2);
    EXPECT_EQ(pickcell("--help").exit_code, 0);
    EXPECT_NE(pickcell("--version").output.find("pickcell 0."), std::string::npos);
}

}  // namespace
}  // namespace pickcell
