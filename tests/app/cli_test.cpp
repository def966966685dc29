// The pickcell executable as a user runs it: exit codes, messages, files.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <fstream>

#include "core/cloud_io.h"
#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

const std::string kData = PICKCELL_SHARED_DATA;

using CliRun = testing::PickcellRun;

CliRun pickcell(const std::string& args) { return testing::runPickcell(args); }

class Cli : public testing::TempDirTest {
  protected:
};

TEST_F(Cli, ExportsARealPcdToPly) {
    const CliRun r =
        pickcell("export " + kData + "/pcl_milk/milk_cartoon_all_small_clorox.pcd --unit m -o " +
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
    const CliRun sim =
        pickcell("sim render --seed 3 --parts 2 --profiles 200 --columns 300 --out " + path("rec"));
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const CliRun a = pickcell("export " + path("rec") + " -o " + path("rec.pcd"));
    ASSERT_EQ(a.exit_code, 0) << a.output;
    EXPECT_EQ(loadOrganisedPcd(path("rec.pcd")).cols(), 300);
    EXPECT_EQ(loadOrganisedPcd(path("rec.pcd")).rows(), 200);
    const CliRun b =
        pickcell("export " + kData + "/sick_blob_features/image.json -o " + path("b.ply"));
    ASSERT_EQ(b.exit_code, 0) << b.output;
    EXPECT_NE(b.output.find("464786 valid points"), std::string::npos) << b.output;
}

TEST_F(Cli, BadInputGivesAClearMessageAndExitCode) {
    std::ofstream(path("broken.pcd")) << "not a pcd";
    const CliRun r = pickcell("export " + path("broken.pcd") + " -o " + path("x.ply"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("broken.pcd: not a readable PCD"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(path("x.ply")));

    const CliRun wrong_out =
        pickcell("export " + kData + "/sick_blob_features/image.json -o " + path("x.txt"));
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

// An integrator's first hour, by the commands: plate, a taught template, a
// cycle replayed on the teaching scan itself (the pose must be the identity).
TEST_F(Cli, CalibrateTeachAndReplayACycle) {
    ASSERT_EQ(pickcell("sim render --parts 0 --seed 1 --out " + path("empty")).exit_code, 0);
    const CliRun plate =
        pickcell("calibrate plate --scan " + path("empty") + " --out " + path("plate.yaml"));
    ASSERT_EQ(plate.exit_code, 0) << plate.output;
    ASSERT_EQ(pickcell("sim render --parts 1 --placement separated --seed 2 --out " + path("one"))
                  .exit_code,
              0);
    const CliRun add =
        pickcell("template add --db " + path("db") + " --part thing --from " + path("one") +
                 " --plate " + path("plate.yaml") + " --grasp 1,2,3,0,0,90 --symmetry none");
    ASSERT_EQ(add.exit_code, 0) << add.output;
    // The part, a knob on its side, is two clusters (segmentation splits it at
    // its neck, the foot under the head); the template is both (10 698 points
    // for the head alone).
    EXPECT_NE(add.output.find("and its 1 fragment(s)"), std::string::npos) << add.output;
    const std::size_t colon = add.output.find("': ");
    ASSERT_NE(colon, std::string::npos) << add.output;
    EXPECT_GT(std::stoi(add.output.substr(colon + 3)), 20000) << add.output;
    const CliRun list = pickcell("template list --db " + path("db"));
    EXPECT_NE(list.output.find("thing"), std::string::npos) << list.output;

    const CliRun cycle =
        pickcell("cycle --templates " + path("db") + " --plate " + path("plate.yaml") +
                 " --replay " + path("one") + " --out " + path("res"));
    ASSERT_EQ(cycle.exit_code, 0) << cycle.output;
    std::ifstream in(path("res/result.json"));
    const std::string json(std::istreambuf_iterator<char>(in), {});
    const auto number = [&](const std::string& key, std::size_t from) {
        const std::size_t at = json.find("\"" + key + "\":", from);
        return at == std::string::npos ? 1e9 : std::stod(json.substr(json.find(':', at) + 1));
    };
    const std::size_t pose = json.find("\"T_world_part\"");
    ASSERT_NE(pose, std::string::npos) << json;
    // The identity within the matcher's resolution. For this two-piece
    // template the fine ICP's outline term does not vanish at it (measured
    // z -0.047 mm, roll 0.044 deg; exactly 0 with matching.fine_outline
    // off; the head alone, as taught before fragments were: 0.009 mm,
    // 0.015 deg).
    for (const char* k : {"x", "y", "z"}) EXPECT_NEAR(number(k, pose), 0.0, 0.06) << k;
    for (const char* k : {"roll_deg", "pitch_deg", "yaw_deg"})
        EXPECT_NEAR(number(k, pose), 0.0, 0.06) << k;
    EXPECT_TRUE(fs::exists(path("res/overlay.png")));
    EXPECT_NE(pickcell("history --out " + path("res")).output.find(" yes "), std::string::npos);

    EXPECT_EQ(pickcell("template remove --db " + path("db") + " --id 1").exit_code, 0);
    EXPECT_EQ(pickcell("template remove --db " + path("db") + " --id 1").exit_code, 1);
    const CliRun none =
        pickcell("cycle --templates " + path("db") + " --plate " + path("plate.yaml") +
                 " --replay " + path("one") + " --out " + path("res2"));
    EXPECT_EQ(none.exit_code, 1);
    EXPECT_NE(none.output.find("no templates"), std::string::npos) << none.output;
}

TEST_F(Cli, UnknownCommandAndOptionAreUsageErrors) {
    EXPECT_EQ(pickcell("frobnicate").exit_code, 2);
    EXPECT_EQ(pickcell("export --no-such-option").exit_code, 2);
    EXPECT_EQ(pickcell("--help").exit_code, 0);
    EXPECT_NE(pickcell("--version").output.find("pickcell 0."), std::string::npos);
}

}  // namespace
}  // namespace pickcell
