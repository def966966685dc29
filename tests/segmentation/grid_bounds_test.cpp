#include "segmentation/grid_bounds.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_maps.h"

namespace pickcell {
namespace {

class GridBoundsTest : public ::testing::TestWithParam<bool> {};

// The bound must never exceed the true smallest |Δx| (|Δy|) to a member cell
// beyond the window, for any cell, value and radius; and radiusFor must be the
// smallest radius whose per-line bound reaches d.
TEST_P(GridBoundsTest, NeverExceedsTrueGap) {
    test::RandomGridSpec spec;
    spec.mirrored_x = GetParam();
    spec.jitter = 0.08;
    spec.seed = 7;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices cells = validCells(map);
    const GridBounds b = gridBounds(map, cells);
    for (CellIndex q : cells) {
        const int r = map.rowOf(q), c = map.colOf(q);
        for (int radius = 0; radius < 6; ++radius) {
            float gap_x = INFINITY, gap_y = INFINITY;
            for (CellIndex p : cells) {
                if (std::abs(map.colOf(p) - c) > radius) {
                    gap_x = std::min(gap_x, std::abs(map[p].x - map[q].x));
                }
                if (std::abs(map.rowOf(p) - r) > radius) {
                    gap_y = std::min(gap_y, std::abs(map[p].y - map[q].y));
                }
            }
            ASSERT_LE(b.x.outside(c, map[q].x, radius), gap_x);
            ASSERT_LE(b.y.outside(r, map[q].y, radius), gap_y);
            ASSERT_LE(b.x.outsideLine(c, radius), b.x.outside(c, map[q].x, radius));
        }
    }
    // Tight enough to be useful: on a 0.2 mm grid with 0.08 mm jitter, 3 columns away
    // is at least 4 * 0.2 - 2 * 0.08 = 0.64 mm.
    EXPECT_GE(b.x.outsideLine(20, 3), 0.64f - 1e-5f);
    for (int c = 0; c < map.cols(); ++c) {
        const int radius = b.x.radiusFor(c, 0.5f);
        EXPECT_GE(b.x.outsideLine(c, radius), 0.5f);
        if (radius > 0) {
            EXPECT_LT(b.x.outsideLine(c, radius - 1), 0.5f);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Orientation, GridBoundsTest, ::testing::Values(false, true));

TEST(GridBounds, EmptySetHasInfiniteBounds) {
    const RangeMap map(4, 5);
    const GridBounds b = gridBounds(map, CellIndices{});
    EXPECT_TRUE(std::isinf(b.x.outside(2, 0.0f, 0)));
    EXPECT_EQ(b.y.radiusFor(1, 1.0f), 0);
}

}  // namespace
}  // namespace pickcell
