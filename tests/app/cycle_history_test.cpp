#include "app/server/cycle_history.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

class History : public testing::TempDirTest {
  protected:
};

TEST_F(History, AppendsAndListsNewestFirstAcrossReopen) {
    {
        CycleHistory h(path("cycles.sqlite"));
        CycleReport ok;
        ok.ok = true;
        ok.cycle = 1;
        ok.source = "127.0.0.1";
        RobotPick p;
        p.id = 1;
        p.part = "washer";
        p.T_robot_part.translation() = Eigen::Vector3d(1, 2, 3);
        ok.picks.push_back(p);
        ok.stage_ms = {{"acquire", 40.0}, {"segment", 10.5}};
        h.append(ok);
        CycleReport bad;
        bad.cycle = 2;
        bad.error = "camera lost";
        h.append(bad);
    }
    CycleHistory h(path("cycles.sqlite"));
    const auto rows = h.last(10);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0].cycle, 2);
    EXPECT_FALSE(rows[0].ok);
    EXPECT_EQ(rows[0].error, "camera lost");
    EXPECT_EQ(rows[1].picks, 1);
    EXPECT_DOUBLE_EQ(rows[1].total_ms, 50.5);
    EXPECT_NE(rows[1].picks_json.find("\"washer\""), std::string::npos);
    EXPECT_EQ(h.last(1).size(), 1u);
}

TEST_F(History, NotADatabaseIsRefused) {
    std::ofstream(path("junk.sqlite")) << std::string(4096, 'x');
    EXPECT_THROW(CycleHistory h(path("junk.sqlite")), FileError);
    EXPECT_THROW(CycleHistory h("/nonexistent-dir/cycles.sqlite"), FileError);
}

}  // namespace
}  // namespace pickcell
