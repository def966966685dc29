// The evaluation harness itself, on a hand-built scene whose every metric is
// counted by hand: if the harness were wrong, pickcell eval's figures would be.
#include "app/cell/evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

namespace pickcell {
namespace {

// Ten rows by 40 columns; part k holds columns [10k, 10k + 10).
//   part 0 washer  pickable   one selected cluster, matched right, pose 2 mm off
//   part 1 pin     covered    one selected cluster, matched right (a covered pick)
//   part 2 box     pickable   split in two clusters, one selected, matched as disc
//   part 3 disc    pickable   one selected cluster, matched right, exact pose
struct BuiltScene {
    sim::GroundTruth truth;
    CycleOutcome outcome;

    BuiltScene() {
        truth.rows = 10, truth.cols = 40, truth.seed = 42;
        truth.labels.resize(400);
        for (int r = 0; r < 10; ++r) {
            for (int c = 0; c < 40; ++c) truth.labels[r * 40 + c] = static_cast<int16_t>(c / 10);
        }
        const char* names[] = {"washer", "pin", "box", "disc"};
        for (int k = 0; k < 4; ++k) {
            sim::PartTruth p;
            p.id = k;
            p.name = names[k];
            p.T_world_part.translation() = Eigen::Vector3d(10.0 * k, 0, 0);
            p.visible_cells = 100;
            p.pickable = k != 1;
            truth.parts.push_back(p);
        }
        truth.parts[1].occluded_by = {3};
        truth.parts[1].occluded_by_cells = {40};

        auto cells = [](int c0, int c1) {
            CellIndices out;
            for (int r = 0; r < 10; ++r) {
                for (int c = c0; c < c1; ++c) out.push_back(r * 40 + c);
            }
            return out;
        };
        // Clusters: 0 = part 0, 1 = part 1, 2 = left half of part 2, 3 = its right
        // half (not selected), 4 = part 3.
        const int bounds[5][2] = {{0, 10}, {10, 20}, {20, 25}, {25, 30}, {30, 40}};
        for (int k = 0; k < 5; ++k) {
            SegmentedCluster c;
            c.cells = cells(bounds[k][0], bounds[k][1]);
            c.selected = k != 3;
            outcome.segmentation.clusters.push_back(c);
        }
        outcome.selected = {0, 1, 2, 4};
        const char* matched_as[] = {"washer", "pin", "disc", "disc"};
        const double true_x[] = {0.0, 10.0, 20.0, 30.0};
        const double error_x[] = {2.0, 0.0, 0.0, 0.0};
        for (int m = 0; m < 4; ++m) {
            ClusterMatch cm;
            cm.assigned = true;
            cm.covered = cm.at_edge = false;
            cm.pick.cluster = m;
            cm.pick.part = matched_as[m];
            outcome.matching.clusters.push_back(cm);
            outcome.matching.picks.push_back(cm.pick);
            Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
            T.translation().x() = true_x[m] + error_x[m];
            outcome.T_world_model.push_back(T);
            RobotPick rp;
            rp.id = m + 1;
            outcome.report.picks.push_back(rp);
        }
        outcome.ok = outcome.matching.ok = true;
        outcome.report.stage_ms = {{"matching", 12.0}, {"filter", 3.0}};
    }
};

TEST(Evaluation, CountsEveryMetricOfABuiltScene) {
    const BuiltScene b;
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    EXPECT_EQ(s.seed, 42u);
    EXPECT_EQ(s.parts, 4);
    EXPECT_EQ(s.pickable_parts, 3);
    EXPECT_EQ(s.selected_clusters, 4);
    EXPECT_EQ(s.pickable_found, 2);  // parts 0 and 3; part 2 is in two pieces
    EXPECT_EQ(s.over_segmented, 1);
    EXPECT_EQ(s.under_segmented, 0);
    EXPECT_EQ(s.covered_selected, 1);
    EXPECT_EQ(s.identified, 3);
    EXPECT_EQ(s.misidentified, 1);
    EXPECT_EQ(s.unassigned, 0);
    EXPECT_EQ(s.picks, 4);
    ASSERT_EQ(s.false_picks.size(), 3u);
    EXPECT_EQ(s.false_picks[0].false_reason, "pose error");  // the deliberately wrong pose
    EXPECT_NEAR(s.false_picks[0].error_mm, 2.0, 1e-12);
    EXPECT_EQ(s.false_picks[1].false_reason, "covered part");
    EXPECT_EQ(s.false_picks[1].covered_cells, 40);
    EXPECT_EQ(s.false_picks[2].false_reason, "wrong part");
    EXPECT_EQ(s.false_picks[2].truth, "box");
    // Pose errors of the picks whose part is right: 2, 0, 0 mm.
    EXPECT_EQ(s.pose_error_mm.size(), 3u);
    EXPECT_TRUE(s.first_pick_false);  // the washer 2 mm off is the first pick
    EXPECT_FALSE(s.first_pick_right);
}

// Split by how a part lies: the disc lies on the pin (it occludes it), the
// others on the plate.
TEST(Evaluation, SplitsTheRatesByHowThePartLies) {
    BuiltScene b;
    b.truth.parts[3].occludes = {1};
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    // On the plate: washer (found), box (two pieces), pin (covered: not pickable).
    EXPECT_EQ(s.on_plate.pickable, 2);
    EXPECT_EQ(s.on_plate.found, 1);
    EXPECT_EQ(s.on_plate.selected, 3);    // washer, pin, the box's selected half
    EXPECT_EQ(s.on_plate.identified, 2);  // the box half was matched as a disc
    EXPECT_EQ(s.on_parts.pickable, 1);
    EXPECT_EQ(s.on_parts.found, 1);
    EXPECT_EQ(s.on_parts.selected, 1);
    EXPECT_EQ(s.on_parts.identified, 1);
    const nlohmann::json j = summaryJson({s, s});
    const nlohmann::json& plate = j["by_rest"]["on_plate"];
    EXPECT_EQ(plate["pickable_parts"], 4);
    EXPECT_EQ(plate["pickable_found"], 2);
    EXPECT_DOUBLE_EQ(plate["pickable_found_rate"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(plate["identification_rate"].get<double>(), 4.0 / 6.0);
    EXPECT_EQ(j["by_rest"]["on_parts"]["identified"], 2);
    EXPECT_NE(summaryTable({s}).find("1 of 2 (50.0 %) / 1 of 1 (100.0 %)"), std::string::npos);
}

TEST(Evaluation, AGoodPoseWithinTheBoundsIsNoFalsePick) {
    BuiltScene b;
    b.outcome.T_world_model[0].translation().x() = 0.9;  // 0.9 mm: within 1 mm
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    EXPECT_EQ(s.false_picks.size(), 2u);
    EXPECT_TRUE(s.first_pick_right);
    EXPECT_FALSE(s.first_pick_false);
    b.outcome.report.picks.clear();  // no pick: the first is neither
    b.outcome.matching.picks.clear();
    const SceneScore none = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    EXPECT_FALSE(none.first_pick_right || none.first_pick_false);
}

TEST(Evaluation, AMergedClusterIsUnderSegmentedAndFindsNoPart) {
    BuiltScene b;
    // Parts 0 and 3 in one cluster (part 3 holds half of it).
    CellIndices& c0 = b.outcome.segmentation.clusters[0].cells;
    const CellIndices& c4 = b.outcome.segmentation.clusters[4].cells;
    c0.insert(c0.end(), c4.begin(), c4.begin() + 50);
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    EXPECT_EQ(s.under_segmented, 1);
    EXPECT_EQ(s.pickable_found, 0);  // part 0 merged, part 3 now in two clusters
}

TEST(Evaluation, APieceJoinedIntoItsPartsClusterIsCountedInIt) {
    BuiltScene b;
    // Both halves of part 2 selected; the matcher joined the right one into
    // the left one (pick_cycle.cpp gives the left one the union's cells) and
    // identified the union as the box.
    std::vector<SegmentedCluster>& clusters = b.outcome.segmentation.clusters;
    CellIndices& left = clusters[2].cells;
    left.insert(left.end(), clusters[3].cells.begin(), clusters[3].cells.end());
    std::sort(left.begin(), left.end());
    clusters[3].selected = true;
    clusters[3].joined_into = 2;
    b.outcome.selected.push_back(3);
    ClusterMatch piece;
    piece.piece_of = 2;
    b.outcome.matching.clusters.push_back(piece);
    b.outcome.matching.clusters[2].pick.part = "box";
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    EXPECT_EQ(s.selected_clusters, 4);  // not 5: the piece is in its part's cluster
    EXPECT_EQ(s.joined_fragments, 1);
    EXPECT_EQ(s.over_segmented, 0);
    EXPECT_EQ(s.pickable_found, 3);
    EXPECT_EQ(s.identified, 4);
    EXPECT_EQ(s.unassigned, 0);  // the piece's own (empty) match is not counted
}

TEST(Evaluation, SpreadIsMedianNearestRankP95AndMax) {
    const Spread s = spread({5, 1, 4, 2, 3});
    EXPECT_DOUBLE_EQ(s.median, 3);
    EXPECT_DOUBLE_EQ(s.p95, 5);
    EXPECT_DOUBLE_EQ(s.max, 5);
    std::vector<double> v;
    for (int i = 1; i <= 100; ++i) v.push_back(i);
    EXPECT_DOUBLE_EQ(spread(v).median, 50.5);
    EXPECT_DOUBLE_EQ(spread(v).p95, 95);
    EXPECT_DOUBLE_EQ(spread({}).max, 0);
}

TEST(Evaluation, SummaryJsonHasTheDocumentedKeysAndSums) {
    const BuiltScene b;
    const SceneScore s = scoreCycle(b.outcome, b.truth, EvaluationParams{});
    const nlohmann::json j = summaryJson({s, s});
    for (const char* key : {"scenes", "pickable_parts", "pickable_found_rate", "covered_selected",
                            "identification_rate", "unassigned", "false_picks", "pose_error_mm",
                            "pose_error_deg", "stage_ms", "cycle_ms"}) {
        EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["scenes"], 2);
    EXPECT_EQ(j["pickable_parts"], 6);
    EXPECT_DOUBLE_EQ(j["pickable_found_rate"].get<double>(), 4.0 / 6.0);
    EXPECT_EQ(j["covered_selected"], 2);
    EXPECT_DOUBLE_EQ(j["identification_rate"].get<double>(), 6.0 / 8.0);
    EXPECT_EQ(j["false_picks"], 6);
    EXPECT_EQ(j["first_picks_right"], 0);
    EXPECT_EQ(j["first_picks_false"], 2);
    EXPECT_DOUBLE_EQ(j["pose_error_mm"]["max"].get<double>(), 2.0);
    EXPECT_DOUBLE_EQ(j["stage_ms"]["matching"]["median"].get<double>(), 12.0);
    for (const char* k : {"median", "p95", "max"}) EXPECT_TRUE(j["pose_error_deg"].contains(k));
}

}  // namespace
}  // namespace pickcell
