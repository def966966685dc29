// `pickcell eval` end to end: simulated scenes through the real pipeline, the
// JSON a machine reads, and the same metrics for the same seed.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

using testing::runPickcell;

class Eval : public testing::TempDirTest {};

nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST_F(Eval, ThreeScenesGiveConsistentFiguresAndTheSameMetricsTwice) {
    const std::string args = "eval --scenes 3 --seed 1 --clutter low --templates " +
                             path("templates") + " --out " + path("out");
    const auto first = runPickcell(args + " --json " + path("a.json"));
    const nlohmann::json a = readJson(path("a.json"));
    ASSERT_EQ(a["scenes"], 3) << first.output;
    for (const char* key : {"scenes", "pickable_parts", "pickable_found_rate", "covered_selected",
                            "identification_rate", "unassigned", "false_picks", "pose_error_mm",
                            "pose_error_deg", "stage_ms", "cycle_ms"}) {
        EXPECT_TRUE(a.contains(key)) << key;
    }
    EXPECT_EQ(first.exit_code, a["false_picks"] == 0 ? 0 : 1) << first.output;
    EXPECT_GT(a["pickable_parts"].get<int>(), 0);
    EXPECT_LE(a["pickable_found"].get<int>(), a["pickable_parts"].get<int>());
    EXPECT_EQ(a["false_picks"].get<std::size_t>(), a["false_pick_list"].size());
    EXPECT_GT(a["picks"].get<int>(), 0);
    EXPECT_LE(a["pose_error_mm"]["median"].get<double>(), a["pose_error_mm"]["p95"].get<double>());
    EXPECT_TRUE(a["stage_ms"].contains("matching"));
    int scene_picks = 0;
    for (const auto& s : a["per_scene"]) scene_picks += s["picks"].get<int>();
    EXPECT_EQ(scene_picks, a["picks"].get<int>());
    EXPECT_NE(first.output.find("FALSE PICKS"), std::string::npos) << first.output;

    // Same seed, templates now loaded: the same metrics (timings aside).
    runPickcell(args + " --json " + path("b.json"));
    nlohmann::json b = readJson(path("b.json"));
    nlohmann::json a_metrics = a;
    for (nlohmann::json* j : {&a_metrics, &b}) {
        j->erase("stage_ms");
        j->erase("cycle_ms");
    }
    EXPECT_EQ(a_metrics, b);
}

// matching.join_fragments end to end: on seeds 2-3 knobs and brackets split
// at their own walls are matched whole. More parts found and picked than with
// the option off, none of them false.
TEST_F(Eval, JoiningFragmentsFindsSplitPartsWithoutFalsePicks) {
    { std::ofstream(path("join.yaml")) << "matching:\n  join_fragments: true\n"; }
    const std::string args =
        "eval --scenes 2 --seed 2 --templates " + path("templates") + " --out " + path("out");
    const auto off = runPickcell(args + " --json " + path("off.json"));
    const auto on =
        runPickcell(args + " --config " + path("join.yaml") + " --json " + path("on.json"));
    const nlohmann::json a = readJson(path("off.json")), b = readJson(path("on.json"));
    EXPECT_EQ(a["joined_fragments"].get<int>(), 0) << off.output;
    EXPECT_GT(b["joined_fragments"].get<int>(), 0) << on.output;
    EXPECT_EQ(b["false_picks"].get<int>(), 0) << on.output;
    EXPECT_EQ(on.exit_code, 0) << on.output;
    EXPECT_GT(b["pickable_found"].get<int>(), a["pickable_found"].get<int>());
    EXPECT_GT(b["picks"].get<int>(), a["picks"].get<int>());
    EXPECT_GT(b["identified"].get<int>(), a["identified"].get<int>());
}

TEST_F(Eval, RejectsAnUnknownPart) {
    const auto r = runPickcell("eval --scenes 1 --parts washer,sprocket --out " + path("out"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("sprocket"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace pickcell
