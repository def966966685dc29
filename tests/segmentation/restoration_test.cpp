#include "segmentation/restoration.h"

#include <gtest/gtest.h>

#include <algorithm>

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

}  // namespace
}  // namespace pickcell
