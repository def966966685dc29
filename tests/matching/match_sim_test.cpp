// End to end on rendered height-map scenes with known poses: identification,
// pose accuracy, unassigned clusters, pick order, thread independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>

#include "matching/match.h"
#include "part_scenes.h"

namespace pickcell {
namespace {

using test::Part;
using test::Placed;

struct PoseError {
    double mm, deg;
};

// Error up to the part's symmetry: the smallest error over the symmetric
// equivalents of the truth.
PoseError poseError(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth,
                    const Symmetry& sym) {
    const double mm = (est.translation() - truth.translation()).norm();
    if (sym.kind == Symmetry::Kind::kContinuous) {
        const Eigen::Vector3d a = est.linear() * sym.axis, b = truth.linear() * sym.axis;
        return {mm, std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI};
    }
    const int n = sym.kind == Symmetry::Kind::kCyclic ? sym.order : 1;
    double deg = 1e9;
    for (int k = 0; k < n; ++k) {
        const Eigen::Matrix3d S = Eigen::AngleAxisd(2 * M_PI * k / n, sym.axis).toRotationMatrix();
        const Eigen::AngleAxisd d(est.linear().transpose() * truth.linear() * S);
        deg = std::min(deg, std::abs(d.angle()) * 180 / M_PI);
    }
    return {mm, deg};
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

class MatchSimTest : public ::testing::Test {
  protected:
    void SetUp() override {
        parts = {test::box(30, 18, 10), test::cylinder(10, 12), test::lShape(), test::wedge(),
                 test::pyramid()};
        for (int k = 0; k < 4; ++k)
            templates.push_back(test::makeTemplate(parts[k], k + 1, sensor, 100 + k));
    }
    // 3 x 3 slots, 43 mm apart, random part, yaw in [0, 360°), jittered
    // position; slot 4 holds the part without a template.
    test::Scene scene(uint32_t seed, std::vector<Placed>& placed) const {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> yaw(0.0, 2 * M_PI), jitter(-1.5, 1.5);
        std::uniform_int_distribution<int> which(0, 3);
        placed.clear();
        for (int s = 0; s < 9; ++s) {
            const int part = s == 4 ? 4 : which(rng);
            placed.push_back({part, test::pose(yaw(rng), 21.5 + 43 * (s % 3) + jitter(rng),
                                               21.5 + 43 * (s / 3) + jitter(rng))});
        }
        return test::render(parts, placed, 650, 867, 0.0, 0.0, sensor, seed);
    }
    // The scene of `seed` matched once after set(true) and once after set(false).
    std::pair<MatchResult, MatchResult> matchOnOff(uint32_t seed,
                                                   const std::function<void(bool)>& set) {
        std::vector<Placed> placed;
        const test::Scene sc = scene(seed, placed);
        set(true);
        MatchResult on = matchClusters(sc.map, sc.clusters, templates, params);
        set(false);
        MatchResult off = matchClusters(sc.map, sc.clusters, templates, params);
        return {std::move(on), std::move(off)};
    }
    std::vector<Part> parts;
    std::vector<Template> templates;
    test::Sensor sensor;
    MatchingParams params;
};

TEST_F(MatchSimTest, IdentifiesPartsAndPosesFromAnyYaw) {
    std::vector<double> mm, deg;
    int unknown = 0;
    for (uint32_t seed : {11u, 12u, 13u}) {
        std::vector<Placed> placed;
        const test::Scene sc = scene(seed, placed);
        const MatchResult r = matchClusters(sc.map, sc.clusters, templates, params);
        ASSERT_TRUE(r.ok) << r.message;
        ASSERT_EQ(r.clusters.size(), placed.size());
        int picks = 0;
        for (std::size_t c = 0; c < placed.size(); ++c) {
            const ClusterMatch& m = r.clusters[c];
            const Part& truth = parts[placed[c].part];
            if (placed[c].part == 4) {
                EXPECT_FALSE(m.assigned) << "a part without a template was assigned to "
                                         << templates[m.pick.template_index].part;
                ++unknown;
                continue;
            }
            ASSERT_TRUE(m.assigned) << truth.name << " seed " << seed << ": " << m.reason;
            ++picks;
            const Template& t = templates[m.pick.template_index];
            EXPECT_EQ(t.part, truth.name) << "seed " << seed << " cluster " << c;
            const PoseError e = poseError(m.pick.T_world_part, placed[c].T_world_part, t.symmetry);
            const TemplateScore& ts = m.scores[m.pick.template_index];
            std::printf("%-9s OF %5.1f%% EF %.3f mm  err %.4f mm %.4f deg  %d rounds %s\n",
                        truth.name.c_str(), m.pick.overlap_percent, m.pick.error_mm, e.mm, e.deg,
                        ts.iterations, ts.message.c_str());
            if (t.symmetry.kind == Symmetry::Kind::kNone) {
                mm.push_back(e.mm), deg.push_back(e.deg);
                EXPECT_LE(e.mm, 0.3);
                EXPECT_LE(e.deg, 0.5);
            } else {
                EXPECT_LE(e.mm, 0.3);
                EXPECT_LE(e.deg, 0.5);
            }
            // The grasp goes through the same pose.
            ASSERT_EQ(m.pick.T_world_grasp.size(), 1u);
            EXPECT_TRUE(m.pick.T_world_grasp[0].isApprox(m.pick.T_world_part * t.grasps[0]));
        }
        EXPECT_EQ(static_cast<int>(r.picks.size()), picks);
        for (std::size_t k = 1; k < r.picks.size(); ++k) {
            EXPECT_GE(r.picks[k - 1].top_z_mm, r.picks[k].top_z_mm);  // topmost first
        }
    }
    EXPECT_EQ(unknown, 3);
    ASSERT_GE(mm.size(), 5u);
    EXPECT_LE(median(mm), 0.1);
    EXPECT_LE(median(deg), 0.1);
    std::printf("asymmetric parts: %zu, median %.4f mm %.4f deg\n", mm.size(), median(mm),
                median(deg));
}

TEST_F(MatchSimTest, SameResultForOneAndManyThreads) {
    std::vector<Placed> placed;
    const test::Scene sc = scene(21, placed);
    params.threads = 1;
    const MatchResult one = matchClusters(sc.map, sc.clusters, templates, params);
    params.threads = 2;
    const MatchResult many = matchClusters(sc.map, sc.clusters, templates, params);
    ASSERT_EQ(one.clusters.size(), many.clusters.size());
    for (std::size_t c = 0; c < one.clusters.size(); ++c) {
        const ClusterMatch &a = one.clusters[c], &b = many.clusters[c];
        EXPECT_EQ(a.assigned, b.assigned);
        ASSERT_EQ(a.scores.size(), b.scores.size());
        for (std::size_t t = 0; t < a.scores.size(); ++t) {
            EXPECT_EQ(a.scores[t].overlap_percent, b.scores[t].overlap_percent);
            EXPECT_EQ(a.scores[t].error_mm, b.scores[t].error_mm);
            EXPECT_EQ(a.scores[t].T_world_part.matrix(), b.scores[t].T_world_part.matrix());
        }
    }
    ASSERT_EQ(one.picks.size(), many.picks.size());
    for (std::size_t k = 0; k < one.picks.size(); ++k)
        EXPECT_EQ(one.picks[k].cluster, many.picks[k].cluster);
}

// The fine-stage check (MatchingParams::fine_check_round) stops only pairs
// that would not have become candidates, and leaves every result as without it.
TEST_F(MatchSimTest, TheFineCheckStopsOnlyPairsThatCannotBeCandidates) {
    int stopped = 0;
    for (uint32_t seed : {11u, 12u}) {
        const auto [on, off] =
            matchOnOff(seed, [&](bool check) { params.fine_check_round = check ? 6 : 0; });
        ASSERT_EQ(on.clusters.size(), off.clusters.size());
        for (std::size_t c = 0; c < on.clusters.size(); ++c) {
            const ClusterMatch &a = on.clusters[c], &b = off.clusters[c];
            EXPECT_EQ(a.assigned, b.assigned);
            EXPECT_EQ(a.pick.template_index, b.pick.template_index);
            ASSERT_EQ(a.scores.size(), b.scores.size());
            for (std::size_t t = 0; t < a.scores.size(); ++t) {
                const TemplateScore &x = a.scores[t], &y = b.scores[t];
                if (x.message.rfind("stopped after", 0) == 0) {
                    ++stopped;
                    EXPECT_FALSE(y.candidate) << "cluster " << c << " template " << t;
                    continue;
                }
                EXPECT_EQ(x.candidate, y.candidate);
                EXPECT_EQ(x.message, y.message);
                if (!x.usable) continue;  // area-bound or coarse-stage rejects: no scores
                EXPECT_NEAR(x.overlap_percent, y.overlap_percent, 1e-6);
                EXPECT_NEAR(x.error_mm, y.error_mm, 1e-6);
                EXPECT_TRUE(x.T_world_part.isApprox(y.T_world_part, 1e-9));
            }
        }
        EXPECT_EQ(on.picks.size(), off.picks.size());
    }
    EXPECT_GT(stopped, 0);  // wrong templates whose ICP would run every round
}

// The EF bound of the check: a near-copy of the right template (5 % larger)
// stops once the right one, matched first as the closest in area, is a
// candidate; without the bound it runs on, and the picks are the same.
TEST_F(MatchSimTest, ATemplateThatCannotBeatTheFirstCandidateStops) {
    templates.push_back(test::makeTemplate(test::box(31.5, 18.9, 10.5), 9, sensor, 109));
    auto boundStops = [](const MatchResult& r) {
        int n = 0;
        for (const ClusterMatch& m : r.clusters) {
            for (const TemplateScore& s : m.scores)
                n += s.message.find("out of reach of the cluster's first candidate") !=
                     std::string::npos;
        }
        return n;
    };
    int stopped = 0;
    for (uint32_t seed : {11u, 12u}) {
        const auto [on, off] = matchOnOff(
            seed, [&](bool bound) { params.fine_check_ef_margin_mm = bound ? 0.3 : 0.0; });
        stopped += boundStops(on);
        EXPECT_EQ(boundStops(off), 0);
        ASSERT_EQ(on.picks.size(), off.picks.size());
        for (std::size_t k = 0; k < on.picks.size(); ++k) {
            EXPECT_EQ(on.picks[k].cluster, off.picks[k].cluster);
            EXPECT_EQ(on.picks[k].template_index, off.picks[k].template_index);
            EXPECT_TRUE(on.picks[k].T_world_part.isApprox(off.picks[k].T_world_part, 1e-9));
        }
    }
    EXPECT_GT(stopped, 0);
}

TEST_F(MatchSimTest, NoTemplatesLeavesEveryClusterUnassigned) {
    std::vector<Placed> placed;
    const test::Scene sc = scene(31, placed);
    const MatchResult r = matchClusters(sc.map, sc.clusters, {}, params);
    ASSERT_TRUE(r.ok);
    EXPECT_TRUE(r.picks.empty());
    for (const ClusterMatch& m : r.clusters) EXPECT_FALSE(m.assigned);
}

TEST_F(MatchSimTest, InvalidParamsAreReported) {
    params.min_overlap_percent = 150.0;
    const MatchResult r = matchClusters(RangeMap(2, 2), {}, templates, params);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("min_overlap_percent"), std::string::npos);
}

}  // namespace
}  // namespace pickcell
