// `pickcell replay` as a user runs it: a folder of recordings with a corrupt
// PCD among them and a real SICK height map, replayed twice. Every result file
// but timings.json must be byte-identical between the runs, the corrupt input
// must fail with a message naming it while the batch goes on, and the exit
// code must say that an input failed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tests/app/taught_cell.h"
#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every file below dir, relative, timings excluded.
std::set<std::string> resultFiles(const fs::path& dir) {
    std::set<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file() && e.path().filename() != "timings.json") {
            files.insert(fs::relative(e.path(), dir).string());
        }
    }
    return files;
}

class Replay : public testing::TempDirTest {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        ASSERT_EQ(testing::teachCell(dir_.string()), "");
        ASSERT_EQ(run("sim render --parts 3 --placement separated --seed 2 --out " +
                      path("scans/a-separated")),
                  0);
        ASSERT_EQ(run("sim render --parts 3 --seed 5 --out " + path("scans/c-pile")), 0);
        // Sorted between the two: the batch must go on after it.
        write("scans/b-corrupt.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4\n");
    }
    int run(const std::string& args) {
        const testing::PickcellRun r = testing::runPickcell(args);
        EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
        return r.exit_code;
    }
    testing::PickcellRun replay(const std::string& out) {
        return testing::runPickcell("replay " + path("scans") + " " + PICKCELL_SHARED_DATA +
                                    "/sick_blob_features/image.json --templates " + path("db") +
                                    " --plate " + path("plate.yaml") + " --out " + path(out));
    }
};

TEST_F(Replay, TwoRunsAreByteIdenticalAndACorruptInputDoesNotStopTheBatch) {
    const testing::PickcellRun first = replay("r1");
    const testing::PickcellRun second = replay("r2");
    EXPECT_EQ(first.exit_code, 1) << first.output;  // one input failed
    EXPECT_EQ(second.exit_code, 1) << second.output;
    EXPECT_NE(first.output.find("b-corrupt.pcd"), std::string::npos) << first.output;
    // No terminal here: no progress bar in the captured output.
    EXPECT_EQ(first.output.find("\r"), std::string::npos);

    const std::string summary = read("r1/summary.csv");
    std::istringstream lines(summary);
    std::vector<std::string> rows;
    for (std::string l; std::getline(lines, l);) rows.push_back(l);
    ASSERT_EQ(rows.size(), 5u) << summary;  // header + 4 inputs, in order
    EXPECT_NE(rows[1].find("a-separated,ok,"), std::string::npos) << rows[1];
    // The taught part lies in this scene: matching and its pick are compared too.
    EXPECT_EQ(rows[1].find(",0,1 picks"), std::string::npos) << rows[1];
    EXPECT_NE(rows[1].find(",1 picks from "), std::string::npos) << rows[1];
    EXPECT_NE(rows[2].find("b-corrupt.pcd,,failed,"), std::string::npos) << rows[2];
    EXPECT_NE(rows[3].find("c-pile,ok,"), std::string::npos) << rows[3];
    EXPECT_NE(rows[4].find("image.json"), std::string::npos) << rows[4];
    EXPECT_TRUE(fs::exists(dir_ / "r1/a-separated/result.json"));
    EXPECT_TRUE(fs::exists(dir_ / "r1/c-pile/result.json"));
    EXPECT_TRUE(fs::exists(dir_ / "r1/c-pile/timings.json"));
    EXPECT_FALSE(fs::exists(dir_ / "r1/b-corrupt"));

    const std::set<std::string> files = resultFiles(dir_ / "r1");
    EXPECT_GE(files.size(), 5u);
    EXPECT_EQ(files, resultFiles(dir_ / "r2"));
    for (const std::string& f : files) {
        EXPECT_TRUE(bytes(dir_ / "r1" / f) == bytes(dir_ / "r2" / f)) << f << " differs";
    }
}

TEST_F(Replay, OnlyGoodInputsExitZero) {
    const testing::PickcellRun r =
        testing::runPickcell("replay " + path("scans/a-separated") + " --templates " + path("db") +
                             " --plate " + path("plate.yaml") + " --out " + path("r"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("1 inputs, 0 failed"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace pickcell
