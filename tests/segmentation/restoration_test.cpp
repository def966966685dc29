#include "segmentation/restoration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "segmentation/clustering.h"
#include "test_maps.h"

namespace pickcell {
namespace {

bool contains(const CellIndices& cells, CellIndex i) {
    return std::binary_search(cells.begin(), cells.end(), i);
}

// Two plates at the same height joined by a strip of object cells the filter
// removed (columns 10..15). Left cluster = columns 0..9, right = 16..25. The grid
// step, 0.125 mm, is exact in binary, so equal distances are equal floats.
class RestorationTest : public ::testing::Test {
  protected:
    void SetUp() override {
        map = RangeMap(10, 40);
        test::fillBox(map, 0, 9, 0, 25, 1.0f, 0.125f);
        test::fillBox(map, 0, 9, 32, 39, 1.0f, 0.125f);  // a block 0.875 mm beyond a gap
        object = validCells(map);
        for (CellIndex i : object) {
            const int c = map.colOf(i);
            if (c <= 9) left.push_back(i);
            if (c >= 16 && c <= 25) right.push_back(i);
        }
        metric.distance_mm = 0.15;  // joins 4-neighbours (0.125 mm), not diagonals (0.177)
    }
    RangeMap map;
    CellIndices object, left, right;
    ClusteringParams metric;
};

TEST_F(RestorationTest, StripSplitsBetweenNeighboursWithoutStealing) {
    const Restoration r = restoreClusters(map, object, {left, right}, metric, RestorationParams{});
    ASSERT_TRUE(r.ok);
    ASSERT_EQ(r.clusters.size(), 2u);
    for (CellIndex i : object) {
        const int c = map.colOf(i);
        // Step s reaches column 9 + s from the left and 16 - s from the right; at
        // step 3 columns 12 and 13 join their own side, so the strip splits in half.
        if (c <= 12) {
            EXPECT_TRUE(contains(r.clusters[0], i)) << c;
        }
        if (c >= 13 && c <= 25) {
            EXPECT_TRUE(contains(r.clusters[1], i)) << c;
        }
        if (c >= 32) {
            EXPECT_FALSE(contains(r.clusters[0], i));
            EXPECT_FALSE(contains(r.clusters[1], i));
        }
    }
    EXPECT_EQ(r.clusters[0].size(), 10u * 13);
    EXPECT_EQ(r.clusters[1].size(), 10u * 13);
    EXPECT_EQ(r.regained, 10 * 6);
    EXPECT_EQ(r.unclaimed, 10 * 8);  // the block beyond the gap is nobody's
    EXPECT_EQ(r.steps, 3);
}

TEST_F(RestorationTest, OddGapTieGoesToLowerClusterAndStepsLimitGrowth) {
    // Strip columns 10..14 (right cluster from 15): column 12 is 3 steps from both
    // sides at equal distance; the tie goes to cluster 0.
    CellIndices right15 = right;
    for (int r = 0; r < 10; ++r) right15.push_back(map.index(r, 15));
    std::sort(right15.begin(), right15.end());
    const Restoration r = restoreClusters(map, object, {left, right15}, metric, {});
    for (int row = 0; row < 10; ++row) {
        EXPECT_TRUE(contains(r.clusters[0], map.index(row, 12)));
    }
    RestorationParams one;
    one.max_steps = 1;
    const Restoration s = restoreClusters(map, object, {left, right}, metric, one);
    EXPECT_EQ(s.regained, 20);  // columns 10 and 15 only
    EXPECT_EQ(s.steps, 1);
    EXPECT_FALSE(contains(s.clusters[0], map.index(0, 11)));
}

// cluster_unclaimed: the block beyond the gap, which no cluster reaches, is
// a cluster of its own; a ledge 1 mm over the right cluster's edge (beyond
// d_ThE, but touching it) is not: a face restoration missed, not a part.
TEST_F(RestorationTest, UnclaimedSurfacesApartFromEveryClusterBecomeClusters) {
    for (int r = 0; r < 10; ++r) map.at(r, 26) = {26 * 0.125f, r * 0.125f, 2.0f};
    object = validCells(map);
    metric.min_points = 5;
    const Restoration r = restoreClusters(map, object, {left, right}, metric, {});
    const std::vector<CellIndices> extra = unclaimedClusters(map, object, r.clusters, metric);
    ASSERT_EQ(extra.size(), 1u);
    EXPECT_EQ(extra[0].size(), 80u);
    for (CellIndex i : extra[0]) EXPECT_GE(map.colOf(i), 32);
    metric.min_points = 100;  // the block is then noise
    EXPECT_TRUE(unclaimedClusters(map, object, r.clusters, metric).empty());
}

TEST_F(RestorationTest, ClusterCellsNeverChangeOwner) {
    // A cluster cell sits closer to the other cluster's cells than to its own: it
    // still stays where it is; only unowned cells move.
    CellIndices left_plus = left;
    left_plus.push_back(map.index(5, 15));
    std::sort(left_plus.begin(), left_plus.end());
    const Restoration r = restoreClusters(map, object, {left_plus, right}, metric, {});
    EXPECT_TRUE(contains(r.clusters[0], map.index(5, 15)));
    EXPECT_FALSE(contains(r.clusters[1], map.index(5, 15)));
    for (CellIndex i : right) EXPECT_TRUE(contains(r.clusters[1], i));
    RestorationParams off;
    off.enabled = false;
    EXPECT_EQ(restoreClusters(map, object, {left, right}, metric, off).clusters[0], left);
}

// The rule of restoration.h applied literally: every step looks at every unowned
// cell and all its 8-neighbours.
std::vector<int32_t> bruteForceOwners(const RangeMap& map, const CellIndices& object,
                                      const std::vector<CellIndices>& clusters,
                                      const ClusteringParams& metric, int max_steps) {
    std::vector<int32_t> owner(map.size(), -2);
    for (CellIndex i : object) owner[i] = -1;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k]) owner[i] = static_cast<int32_t>(k);
    }
    const float d2 = static_cast<float>(metric.distance_mm * metric.distance_mm);
    for (int step = 0; step < max_steps; ++step) {
        std::vector<int32_t> next = owner;
        bool joined = false;
        for (CellIndex u : object) {
            if (owner[u] != -1) continue;
            float best = std::numeric_limits<float>::infinity();
            int32_t who = -1;
            for (int dr = -1; dr <= 1; ++dr) {
                for (int dc = -1; dc <= 1; ++dc) {
                    const int r = map.rowOf(u) + dr, c = map.colOf(u) + dc;
                    if ((dr == 0 && dc == 0) || r < 0 || c < 0 || r >= map.rows() ||
                        c >= map.cols()) {
                        continue;
                    }
                    const CellIndex v = map.index(r, c);
                    if (owner[v] < 0) continue;
                    const float dv = clusterDistance2(map[u], map[v], metric);
                    if (dv < d2 && (dv < best || (dv == best && owner[v] < who))) {
                        best = dv;
                        who = owner[v];
                    }
                }
            }
            if (who >= 0) {
                next[u] = who;
                joined = true;
            }
        }
        owner.swap(next);
        if (!joined) break;
    }
    return owner;
}

class RestorationRandomTest : public ::testing::TestWithParam<uint32_t> {};

// Random grids: every valid cell is an object cell, every 3rd cell of a few
// clusters (the "filtered" ones) seeds; the fast frontier version must equal the
// literal rule, cell by cell.
TEST_P(RestorationRandomTest, MatchesLiteralRule) {
    test::RandomGridSpec spec;
    spec.seed = GetParam();
    spec.hole_ratio = 0.2;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices object = validCells(map);
    ClusteringParams metric;
    metric.distance_mm = 0.3;
    metric.min_points = 3;
    CellIndices seeds;
    for (std::size_t i = 0; i < object.size(); i += 3) seeds.push_back(object[i]);
    const Clustering clusters = euclideanClusters(map, seeds, metric);
    ASSERT_GT(clusters.clusters.size(), 2u);
    for (int max_steps : {1, 3, 50}) {
        RestorationParams params;
        params.max_steps = max_steps;
        const Restoration r = restoreClusters(map, object, clusters.clusters, metric, params);
        const std::vector<int32_t> want =
            bruteForceOwners(map, object, clusters.clusters, metric, max_steps);
        std::vector<int32_t> got(map.size(), -1);
        for (std::size_t k = 0; k < r.clusters.size(); ++k) {
            for (CellIndex i : r.clusters[k]) got[i] = static_cast<int32_t>(k);
        }
        int regained = 0;
        for (CellIndex i : object) {
            EXPECT_EQ(got[i], std::max(want[i], -1)) << "cell " << i << " steps " << max_steps;
            regained += want[i] >= 0;
        }
        for (const CellIndices& c : clusters.clusters) regained -= static_cast<int>(c.size());
        EXPECT_EQ(r.regained, regained);
    }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RestorationRandomTest, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace pickcell
