// `pickcell eval` end to end: simulated scenes through the real pipeline, the
// JSON a machine reads, and the same metrics for the same seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

using testing::runPickcell;

nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

class Eval : public testing::TempDirTest {
  protected:
    // eval on `scenes` scenes from `seed`, once with these matching options
    // off and once with the defaults: both runs' output and eval.json.
    struct OffOn {
        testing::PickcellRun off, on;
        nlohmann::json a, b;  // off, on
    };
    OffOn runOffAndOn(const std::vector<std::string>& options_off, int seed, int scenes) {
        std::string off;
        for (const std::string& o : options_off) off += o + ": false\n";
        return runOffAndOn(
            off, "--scenes " + std::to_string(scenes) + " --seed " + std::to_string(seed));
    }
    // The same with the matching section `off_matching` (one "key: value"
    // per line) against the defaults, on the scenes `scenes_args` selects.
    OffOn runOffAndOn(const std::string& off_matching, const std::string& scenes_args) {
        std::string yaml = "matching:\n";
        std::istringstream lines(off_matching);
        for (std::string line; std::getline(lines, line);) yaml += "  " + line + "\n";
        return runConfigAndDefaults(yaml, scenes_args);
    }
    // Neither run picks a part falsely.
    static void expectNoFalsePicks(const OffOn& r) {
        EXPECT_EQ(r.a["false_picks"].get<int>(), 0) << r.off.output;
        EXPECT_EQ(r.b["false_picks"].get<int>(), 0) << r.on.output;
    }
    // The defaults count `more` more under `key` than the options off.
    static void expectMore(const OffOn& r, const char* key, int more) {
        EXPECT_EQ(r.b[key].get<int>(), r.a[key].get<int>() + more) << key << "\n" << r.on.output;
    }
    // The same with the cell.yaml text `off_yaml` against the defaults.
    OffOn runConfigAndDefaults(const std::string& off_yaml, const std::string& scenes_args) {
        std::ofstream(path("off.yaml")) << off_yaml;
        const std::string args =
            "eval " + scenes_args + " --templates " + path("templates") + " --out " + path("out");
        OffOn r;
        r.off = runPickcell(args + " --config " + path("off.yaml") + " --json " + path("off.json"));
        r.on = runPickcell(args + " --json " + path("on.json"));
        r.a = readJson(path("off.json"));
        r.b = readJson(path("on.json"));
        return r;
    }
};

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

// The matcher overruling segmentation's occlusion judgment, end to end, each
// on scenes where it matters, against a run with the option off: more parts
// found and picked, none of them false.
struct Overrule {
    const char* option;  // matching.<option>: false turns it off
    const char* metric;  // eval.json count of its effect
    int seed, scenes;
    const char* also_off = nullptr;  // an option that would do its work when it is off
};

void PrintTo(const Overrule& o, std::ostream* os) { *os << o.option; }

class EvalOverrule : public Eval, public ::testing::WithParamInterface<Overrule> {};

TEST_P(EvalOverrule, FindsAndPicksMorePartsWithoutFalsePicks) {
    const Overrule o = GetParam();
    std::vector<std::string> options_off = {o.option};
    if (o.also_off) options_off.emplace_back(o.also_off);
    const OffOn r = runOffAndOn(options_off, o.seed, o.scenes);
    const auto &off = r.off, &on = r.on;
    const nlohmann::json &a = r.a, &b = r.b;
    EXPECT_EQ(a[o.metric].get<int>(), 0) << off.output;
    EXPECT_GT(b[o.metric].get<int>(), 0) << on.output;
    EXPECT_EQ(b["false_picks"].get<int>(), 0) << on.output;
    EXPECT_EQ(on.exit_code, 0) << on.output;
    EXPECT_GT(b["pickable_found"].get<int>(), a["pickable_found"].get<int>());
    EXPECT_GT(b["picks"].get<int>(), a["picks"].get<int>());
    EXPECT_GT(b["identified"].get<int>(), a["identified"].get<int>());
}

// Seed 73: a part split at its own step is matched whole and picked (its
// base is also a touching unidentified piece, so join_neighbours goes off
// too); seed 10: a part judged occluded beside a taller one is found in the
// clear.
INSTANTIATE_TEST_SUITE_P(Options, EvalOverrule,
                         ::testing::Values(Overrule{"join_fragments", "joined_fragments", 73, 1,
                                                    "join_neighbours"},
                                           Overrule{"review_occluded", "reviewed_clusters", 9, 2}),
                         [](const auto& info) { return std::string(info.param.option); });

// Seed 38: stepped parts whose pieces segmentation left side by side are
// identified whole once the matcher joins unidentified touching pieces: more
// parts found, more clusters identified, fewer unassigned, no false pick.
TEST_F(Eval, JoiningTouchingPiecesFindsWholeParts) {
    const OffOn r = runOffAndOn({"join_neighbours"}, 38, 1);
    const auto& on = r.on;
    const nlohmann::json &a = r.a, &b = r.b;
    EXPECT_GT(b["pickable_found"].get<int>(), a["pickable_found"].get<int>()) << on.output;
    EXPECT_GT(b["joined_fragments"].get<int>(), a["joined_fragments"].get<int>());
    EXPECT_GT(b["identified"].get<int>(), a["identified"].get<int>());
    EXPECT_LT(b["unassigned"].get<int>(), a["unassigned"].get<int>());
    EXPECT_EQ(b["false_picks"].get<int>(), 0) << on.output;
    EXPECT_EQ(b["misidentified"].get<int>(), a["misidentified"].get<int>());
}

// Seed 3027 at high clutter: a disc half in a standing box's shadow, which
// a box's face fits (OF 77 %) while the disc's own templates stay under the
// threshold; the disc goes on past the box's outline at its height, so with
// max_continued_percent the box is no candidate: no false pick, none
// misidentified. Without it the disc is picked as a box.
TEST_F(Eval, AFaceFittedToAPieceOfALargerSurfaceIsNotPicked) {
    const OffOn r =
        runOffAndOn("max_continued_percent: 100", "--clutter high --scenes 1 --seed 3027");
    ASSERT_EQ(r.a["false_picks"].get<int>(), 1) << r.off.output;
    EXPECT_EQ(r.a["false_pick_list"][0]["reason"], "wrong part") << r.off.output;
    EXPECT_EQ(r.b["false_picks"].get<int>(), 0) << r.on.output;
    EXPECT_EQ(r.b["misidentified"].get<int>(), 0) << r.on.output;
    EXPECT_EQ(r.b["picks"].get<int>(), r.a["picks"].get<int>() - 1) << r.on.output;
}

// Seed 4018 at low clutter: a box tipped 41° against a blob that lies over
// 567 of its cells, under the box's lower body. Its templates' silhouettes
// are its top in the rest they were taken in; posed 41° off it they miss
// that body, and with them alone (the body files struck from the database's
// index, as a database from before them reads) the box is picked, covered.
// With the body (Template::body) the outline takes it in: no false pick.
TEST_F(Eval, ATippedPartsLowerBodyUnderAnotherIsCover) {
    const std::string args = "eval --clutter low --scenes 1 --seed 4018 --out " + path("out");
    const auto on =
        runPickcell(args + " --templates " + path("templates") + " --json " + path("on.json"));
    const nlohmann::json b = readJson(path("on.json"));
    EXPECT_EQ(b["false_picks"].get<int>(), 0) << on.output;
    // The same database without its body files.
    std::filesystem::copy(path("templates"), path("tops"));
    std::string index;
    {
        std::ifstream in(path("tops") + "/templates.yaml");
        for (std::string line; std::getline(in, line);)
            if (line.find("    body") != 0) index += line + "\n";
    }
    std::ofstream(path("tops") + "/templates.yaml") << index;
    const auto off =
        runPickcell(args + " --templates " + path("tops") + " --json " + path("off.json"));
    const nlohmann::json a = readJson(path("off.json"));
    ASSERT_EQ(a["false_picks"].get<int>(), 1) << off.output;
    EXPECT_EQ(a["false_pick_list"][0]["reason"], "covered part") << off.output;
    EXPECT_EQ(b["picks"].get<int>(), a["picks"].get<int>() - 1) << on.output;
}

// Seed 38: an L bracket whose lying arm segmentation split off from the
// standing one, joined again by the matcher and so picked only in the
// clear, with at most 5 % of its silhouette unseen. The standing arm hides
// a band of the lying one from the sensor: as the part's own shadow
// (matching.shadow_*) that band is no sign of cover and the bracket is
// picked, right; counted unseen, it is not.
TEST_F(Eval, ThePartsOwnShadowIsNoReasonToWithholdIt) {
    const OffOn r = runOffAndOn("shadow_camera_angle_deg: 0", "--scenes 1 --seed 38");
    expectNoFalsePicks(r);
    expectMore(r, "picks", 1);
}

// Seed 2: two knobs on their side, each split by segmentation at its head
// and joined again by the matcher. The clear rule's dark-region test
// withholds them: their shadows reach a higher surface (or leave its
// window). Judged as every other pick is (matching.joined_dark_contact:
// unidentified), a surface an identified part holds is no reason (its model
// answers for its own overhang), and both are picked, right.
TEST_F(Eval, AJoinedPartsShadowIsJudgedAsEveryOtherPicks) {
    const OffOn r = runOffAndOn("joined_dark_contact: clear", "--scenes 1 --seed 2");
    expectNoFalsePicks(r);
    expectMore(r, "picks", 2);
}

// Seed 3: a pin and an L bracket, each judged occluded by segmentation (a
// taller neighbour's box overlaps theirs) and matched on its own. The clear
// rule's dark-region test withholds both: unseen cells of them lie in a
// shadow that reaches a higher surface. Judged as every other pick's
// (matching.reviewed_dark_contact: unidentified), a surface an identified
// part holds is no reason (its model answers for its own overhang): the pin
// is picked, and with it the selected pin beside it, whose shadow reached
// the reviewed one while that was unidentified; the L bracket's shadow
// still reaches an unidentified surface (no pick, and so no selected
// cluster). +1 found, +2 picks, none false.
TEST_F(Eval, AReviewedPartsShadowIsJudgedAsEveryOtherPicks) {
    const OffOn r = runOffAndOn("reviewed_dark_contact: clear", "--scenes 1 --seed 3");
    expectNoFalsePicks(r);
    expectMore(r, "pickable_found", 1);
    expectMore(r, "picks", 2);
}

// Seed 92: two discs on the plate, each beside a taller part whose box
// segmentation finds over theirs. The raw scene's crowding test
// (crowding_check: all) never reviews them: the neighbour's surface is
// higher than their own cells close to them. Judged by the models
// (crowding_check: unidentified), those surfaces are an identified
// neighbour's, whose aligned model keeps more than a cell from the disc's:
// both are reviewed, found and picked, right. +2 found, +2 picks, none
// false.
TEST_F(Eval, AnIdentifiedNeighbourCrowdsAPartOnlyWithItsModel) {
    const OffOn r = runOffAndOn("crowding_check: all", "--scenes 1 --seed 92");
    expectNoFalsePicks(r);
    expectMore(r, "pickable_found", 2);
    expectMore(r, "picks", 2);
}

// Seed 74: a T part standing on its bar, seen mostly as steep faces, whose
// points lie several tenths of a millimetre apart along them. At the
// filter's alpha 1 they were all removed as sparse (no cluster: not found,
// not picked); at the default 2 the part is one cluster, found and picked.
TEST_F(Eval, AFaceTiltedSteeplyAwayIsNotFilteredAsSparse) {
    const OffOn r = runConfigAndDefaults("filter:\n  alpha: 1\n", "--scenes 1 --seed 74");
    expectNoFalsePicks(r);
    expectMore(r, "pickable_found", 1);
    expectMore(r, "picks", 1);
}

// Seed 5017: a blob's flank overhangs a pin by 7 cells of the truth, in the
// blob's shadow; both are identified, their posed models share 1 cell (the
// overhang is a sliver at the blob's outline). Two tests withhold the pin,
// each on its own: its unseen cells within 2 cells of the higher model
// (model_cover_unseen_reach_cells), and the blob's model within a cell of
// the pin's (crowding_check: unidentified). Without both, it is picked,
// covered.
TEST_F(Eval, AnOverhangInAShadowWithinACellOfAModelIsCover) {
    const OffOn r = runOffAndOn("model_cover_unseen_reach_cells: 0\ncrowding_check: all",
                                "--scenes 1 --seed 5017");
    ASSERT_EQ(r.a["false_picks"].get<int>(), 1) << r.off.output;
    EXPECT_EQ(r.a["false_pick_list"][0]["reason"], "covered part") << r.off.output;
    EXPECT_EQ(r.b["false_picks"].get<int>(), 0) << r.on.output;
    EXPECT_EQ(r.b["picks"].get<int>(), r.a["picks"].get<int>() - 1) << r.on.output;
    for (const char* one_off : {"model_cover_unseen_reach_cells: 0", "crowding_check: all"}) {
        std::ofstream(path("one.yaml")) << "matching:\n  " << one_off << "\n";
        const auto run = runPickcell("eval --scenes 1 --seed 5017 --templates " +
                                     path("templates") + " --out " + path("out") + " --config " +
                                     path("one.yaml") + " --json " + path("one.json"));
        const nlohmann::json j = readJson(path("one.json"));
        EXPECT_EQ(j["false_picks"].get<int>(), 0) << one_off << "\n" << run.output;
        EXPECT_EQ(j["picks"].get<int>(), r.b["picks"].get<int>()) << one_off << "\n" << run.output;
    }
}

TEST_F(Eval, RejectsAnUnknownPart) {
    const auto r = runPickcell("eval --scenes 1 --parts washer,sprocket --out " + path("out"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("sprocket"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace pickcell
