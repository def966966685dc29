#include "segmentation/selection.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <tuple>

#include "test_maps.h"

namespace pickcell {
namespace {

CellIndices boxCells(const RangeMap& map, int r0, int r1, int c0, int c1) {
    CellIndices out;
    for (int r = r0; r <= r1; ++r) {
        for (int c = c0; c <= c1; ++c) out.push_back(map.index(r, c));
    }
    return out;
}

// Placement of B_j's interval relative to B_i's [10, 19] on one axis: the four
// relations of the paper's Table 1 (overlapping the low end, the high end, inside,
// containing), giving 4 x 4 = 16 box overlap cases.
std::pair<int, int> relation(int k) {
    switch (k) {
        case 0:
            return {5, 12};  // covers the low end
        case 1:
            return {15, 24};  // covers the high end
        case 2:
            return {12, 16};  // inside
        default:
            return {5, 24};  // contains
    }
}

// (row relation, column relation, upper part is an ellipse rather than a rectangle)
class OverlapCaseTest : public ::testing::TestWithParam<std::tuple<int, int, bool>> {};

// Cluster i: a flat plate at 1 mm filling [10,19]^2 except where j lies on it;
// cluster j: a part at 4 mm filling its box (rectangle) or the ellipse inscribed
// in it. In every case j is on top and i is occluded, with one exception that is
// the paper's rule (margin 0): a rectangular j covers the whole box overlap, so i
// has no point there and both stay. The default margin (3 cells) catches it.
// When j spans i on one axis ("contains") it may cut off a whole side of i: the
// visible part's box then no longer meets j's box and, as in the paper, the two
// are not compared (a known limit of box overlaps: both stay).
TEST_P(OverlapCaseTest, LowerMeanIsOccluded) {
    const auto [row_case, col_case, ellipse] = GetParam();
    const auto [jr0, jr1] = relation(row_case);
    const auto [jc0, jc1] = relation(col_case);
    RangeMap map(30, 30);
    test::fillBox(map, 10, 19, 10, 19, 1.0f);
    CellIndices upper;
    for (CellIndex i : boxCells(map, jr0, jr1, jc0, jc1)) {
        const double u = (map.rowOf(i) - 0.5 * (jr0 + jr1)) / (0.5 * (jr1 - jr0) + 0.5);
        const double v = (map.colOf(i) - 0.5 * (jc0 + jc1)) / (0.5 * (jc1 - jc0) + 0.5);
        if (ellipse && u * u + v * v > 1.0) continue;
        map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 4.0f};
        upper.push_back(i);
    }
    CellIndices lower;
    for (CellIndex i : boxCells(map, 10, 19, 10, 19)) {
        if (map[i].z == 1.0f) lower.push_back(i);
    }
    CellBox o;
    ASSERT_TRUE(boxesOverlap(boundingBox(map, upper), CellBox{10, 19, 10, 19}, &o));
    if (lower.empty()) return;  // "contains" on both axes: j hides i completely
    const std::vector<CellIndices> clusters = {upper, lower};
    const Selection s = selectClusters(map, clusters, SelectionParams{});
    ASSERT_TRUE(s.ok);
    const bool meet = boxesOverlap(boundingBox(map, upper), boundingBox(map, lower), &o);
    if (row_case != 3 && col_case != 3) {
        ASSERT_TRUE(meet);
    }
    if (!meet) {
        EXPECT_EQ(s.selected, (std::vector<uint8_t>{1, 1}));
        return;
    }
    EXPECT_EQ(s.selected, (std::vector<uint8_t>{1, 0}));
    ASSERT_EQ(s.occlusions.size(), 1u);
    EXPECT_EQ(s.occlusions[0].upper, 0);
    EXPECT_EQ(s.occlusions[0].lower, 1);
    EXPECT_EQ(s.occluded_by[1], std::vector<int>{0});
    EXPECT_TRUE(s.occluded_by[0].empty());
    EXPECT_DOUBLE_EQ(s.occlusions[0].upper_mean_z, 4.0);
    EXPECT_DOUBLE_EQ(s.occlusions[0].lower_mean_z, 1.0);
    SelectionParams paper;
    paper.overlap_margin = 0;
    bool lower_in_overlap = false;
    for (CellIndex i : lower) {
        lower_in_overlap |= map.rowOf(i) >= o.row_min && map.rowOf(i) <= o.row_max &&
                            map.colOf(i) >= o.col_min && map.colOf(i) <= o.col_max;
    }
    if (!ellipse) {
        EXPECT_FALSE(lower_in_overlap);
    }
    EXPECT_EQ(selectClusters(map, clusters, paper).selected[1], lower_in_overlap ? 0 : 1);
}

INSTANTIATE_TEST_SUITE_P(Table1, OverlapCaseTest,
                         ::testing::Combine(::testing::Range(0, 4), ::testing::Range(0, 4),
                                            ::testing::Bool()));

TEST(Selection, DisjointBoxesKeepBoth) {
    RangeMap map(30, 30);
    test::fillBox(map, 0, 9, 0, 9, 1.0f);
    test::fillBox(map, 0, 9, 10, 19, 5.0f);  // touching boxes do not overlap
    const Selection s = selectClusters(
        map, {boxCells(map, 0, 9, 0, 9), boxCells(map, 0, 9, 10, 19)}, SelectionParams{});
    EXPECT_EQ(s.selected, (std::vector<uint8_t>{1, 1}));
    EXPECT_TRUE(s.occlusions.empty());
    EXPECT_EQ(s.compared_pairs, 0);
}

TEST(Selection, BoxesOverlapButPointsDoNot) {
    // An L-shaped high cluster and a low square in the L's notch: the boxes overlap,
    // but the overlap region (grown by the margin, 3) holds points of the square
    // only, so both stay.
    RangeMap map(30, 30);
    CellIndices ell = boxCells(map, 0, 19, 0, 3);
    for (CellIndex i : boxCells(map, 16, 19, 4, 19)) ell.push_back(i);
    std::sort(ell.begin(), ell.end());
    const CellIndices square = boxCells(map, 5, 12, 8, 16);
    for (CellIndex i : ell) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 5.0f};
    for (CellIndex i : square) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 1.0f};
    CellBox o;
    ASSERT_TRUE(boxesOverlap(boundingBox(map, ell), boundingBox(map, square), &o));
    const Selection s = selectClusters(map, {ell, square}, SelectionParams{});
    EXPECT_EQ(s.selected, (std::vector<uint8_t>{1, 1}));
    EXPECT_TRUE(s.occlusions.empty());
    // A margin that reaches the L's arms makes the comparison happen.
    SelectionParams wide;
    wide.overlap_margin = 5;
    EXPECT_EQ(selectClusters(map, {ell, square}, wide).selected, (std::vector<uint8_t>{1, 0}));
}

TEST(Selection, EqualHeightsSideBySideKeepBoth) {
    // Two diagonal bars whose boxes overlap at the same height (0.02 mm apart).
    RangeMap map(20, 20);
    CellIndices a, b;
    for (int k = 0; k < 15; ++k) {
        for (int w = 0; w < 2; ++w) {
            a.push_back(map.index(k, k + w));
            b.push_back(map.index(k + 4, k + w));
        }
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    for (CellIndex i : a) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 2.00f};
    for (CellIndex i : b) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 2.02f};
    SelectionParams p;
    EXPECT_EQ(selectClusters(map, {a, b}, p).selected, (std::vector<uint8_t>{1, 1}));
    p.min_height_mm = 0.0;  // the paper's rule: any difference decides
    const Selection s = selectClusters(map, {a, b}, p);
    EXPECT_EQ(s.selected, (std::vector<uint8_t>{0, 1}));
    EXPECT_EQ(s.occluded_by[0], std::vector<int>{1});
}

// Two diagonal bars 3 cells wide on a plate, a high one and a low one 6 rows
// below it: their boxes overlap, so the paper's rule compares them. The 3 cells
// between them in every column decide whether they touch: plate (apart on the
// plate), no data (the upper one's shadow on the lower) or object cells no
// cluster holds.
struct TwoBars {
    RangeMap map{30, 30};
    CellIndices high, low, between;
    TwoBars() {
        test::fillBox(map, 0, 29, 0, 29, 0.0f);
        for (int k = 0; k < 20; ++k) {
            for (int w = 0; w < 3; ++w) {
                high.push_back(map.index(k, k + w));
                low.push_back(map.index(k + 6, k + w));
            }
        }
        for (int r = 0; r < 30; ++r) {
            for (int c = 0; c < 30; ++c) {
                if (r - c >= 1 && r - c <= 3) between.push_back(map.index(r, c));
            }
        }
        std::sort(high.begin(), high.end());
        std::sort(low.begin(), low.end());
        for (CellIndex i : high) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 6.0f};
        for (CellIndex i : low) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, 2.0f};
    }
    void fillBetween(float z) {
        for (CellIndex i : between) map[i] = {map.colOf(i) * 0.1f, map.rowOf(i) * 0.1f, z};
    }
};

TEST(Selection, OnlyClustersThatTouchAreCompared) {
    TwoBars bars;
    bars.fillBetween(0.0f);  // plate between them: apart, both stay
    const std::vector<CellIndices> clusters = {bars.high, bars.low};
    CellBox o;
    ASSERT_TRUE(
        boxesOverlap(boundingBox(bars.map, bars.high), boundingBox(bars.map, bars.low), &o));
    EXPECT_TRUE(touchingPairs(bars.map, clusters, nullptr, 255).empty());
    EXPECT_EQ(selectClusters(bars.map, clusters, SelectionParams{}).selected,
              (std::vector<uint8_t>{1, 1}));
    SelectionParams paper;
    paper.max_contact_gap_cells = 0;  // every box overlap is compared
    EXPECT_EQ(selectClusters(bars.map, clusters, paper).selected, (std::vector<uint8_t>{1, 0}));

    // Object cells that no cluster kept (filtered transition points) bridge.
    bars.fillBetween(4.0f);
    EXPECT_EQ(selectClusters(bars.map, clusters, SelectionParams{}).selected,
              (std::vector<uint8_t>{1, 1}))
        << "without the object cells, valid cells between count as plate";
    EXPECT_EQ(selectClusters(bars.map, clusters, SelectionParams{}, &bars.between).selected,
              (std::vector<uint8_t>{1, 0}));

    // No data between (the high bar's shadow on the low one): touching across
    // 3 cells, so a gap limit of 2 keeps both.
    bars.fillBetween(std::numeric_limits<float>::quiet_NaN());
    EXPECT_EQ(touchingPairs(bars.map, clusters, nullptr, 255),
              (std::vector<std::pair<int, int>>{{0, 1}}));
    EXPECT_EQ(selectClusters(bars.map, clusters, SelectionParams{}).selected,
              (std::vector<uint8_t>{1, 0}));
    SelectionParams short_gap;
    short_gap.max_contact_gap_cells = 2;
    EXPECT_EQ(selectClusters(bars.map, clusters, short_gap).selected, (std::vector<uint8_t>{1, 1}));
    short_gap.max_contact_gap_cells = 3;
    EXPECT_EQ(selectClusters(bars.map, clusters, short_gap).selected, (std::vector<uint8_t>{1, 0}));
}

TEST(Selection, ChainAndDisabled) {
    // C under B under A: B and C are both occluded; A occludes B, B occludes C.
    // C shows through a notch of B, 3 cells from A's box, but B's cells lie
    // between A and C everywhere: A touches B only. (The paper's rule, every
    // box overlap, has A occlude C too.)
    RangeMap map(30, 30);
    test::fillBox(map, 0, 19, 0, 19, 1.0f);
    test::fillBox(map, 5, 14, 5, 14, 3.0f);
    test::fillBox(map, 8, 11, 8, 11, 6.0f);
    test::fillBox(map, 5, 7, 14, 14, 1.0f);
    CellIndices a = boxCells(map, 8, 11, 8, 11), b, c;
    for (CellIndex i : boxCells(map, 5, 14, 5, 14)) {
        if (map[i].z == 3.0f) b.push_back(i);
    }
    for (CellIndex i : boxCells(map, 0, 19, 0, 19)) {
        if (map[i].z == 1.0f) c.push_back(i);
    }
    const Selection s = selectClusters(map, {a, b, c}, SelectionParams{});
    EXPECT_EQ(s.selected, (std::vector<uint8_t>{1, 0, 0}));
    EXPECT_EQ(s.occluded_by[1], std::vector<int>{0});
    EXPECT_EQ(s.occluded_by[2], (std::vector<int>{1}));
    EXPECT_EQ(s.occlusions.size(), 2u);
    SelectionParams paper;
    paper.max_contact_gap_cells = 0;
    EXPECT_EQ(selectClusters(map, {a, b, c}, paper).occluded_by[2], (std::vector<int>{0, 1}));
    SelectionParams off;
    off.enabled = false;
    EXPECT_EQ(selectClusters(map, {a, b, c}, off).selected, (std::vector<uint8_t>{1, 1, 1}));
}

// Two clusters across a strip of w cells without data touch iff w <= the gap;
// the fronts meet in the strip's middle, where stopping them early would show.
TEST(TouchingPairs, AcrossAStripUpToTheGap) {
    for (int w = 1; w <= 12; ++w) {
        RangeMap map(6, 20 + w);
        test::fillBox(map, 0, 5, 0, 9, 1.0f);
        test::fillBox(map, 0, 5, 10 + w, 19 + w, 1.0f);
        const std::vector<CellIndices> clusters = {boxCells(map, 0, 5, 0, 9),
                                                   boxCells(map, 0, 5, 10 + w, 19 + w)};
        const std::vector<uint8_t> both = {1, 1};
        for (int gap = 1; gap <= 12; ++gap) {
            const auto expected = w <= gap ? std::vector<std::pair<int, int>>{{0, 1}}
                                           : std::vector<std::pair<int, int>>{};
            EXPECT_EQ(touchingPairs(map, clusters, nullptr, gap), expected) << w << " " << gap;
            EXPECT_EQ(touchingPairs(map, clusters, nullptr, gap, &both), expected)
                << w << " " << gap;
        }
    }
}

// touchingPairs without grow stops the fronts at half the gap (selection.cpp
// says why); growing every cluster explicitly runs them out to the full gap.
// Seeded scenes of 3 x 3 blocks (no data, plate, unclustered object cells or
// one of 6 clusters), odd and even gaps: the same pairs.
TEST(TouchingPairs, FrontsStoppedAtHalfTheGapFindTheSamePairs) {
    constexpr int kRows = 42, kCols = 60, kBlock = 3, kClusters = 6;
    for (uint32_t seed = 1; seed <= 30; ++seed) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<int> kind(0,
                                                kClusters + 4);  // 0-2 no data, 3 plate, 4 object
        RangeMap map(kRows, kCols);
        std::vector<int> block_kind((kRows / kBlock) * (kCols / kBlock));
        for (int& k : block_kind) k = kind(rng);
        std::vector<CellIndices> clusters(kClusters);
        CellIndices object;
        for (int r = 0; r < kRows; ++r) {
            for (int c = 0; c < kCols; ++c) {
                const int k = block_kind[(r / kBlock) * (kCols / kBlock) + c / kBlock];
                if (k <= 2) continue;  // missing
                map.at(r, c) = {c * 0.1f, r * 0.1f, k == 3 ? 0.0f : 1.0f};
                if (k == 3) continue;  // plate
                object.push_back(map.index(r, c));
                if (k >= 5) clusters[k - 5].push_back(map.index(r, c));
            }
        }
        const std::vector<uint8_t> all(kClusters, 1);
        for (int gap : {1, 2, 3, 4, 5, 8, 13, 255}) {
            EXPECT_EQ(touchingPairs(map, clusters, &object, gap),
                      touchingPairs(map, clusters, &object, gap, &all))
                << "seed " << seed << " gap " << gap;
        }
    }
}

}  // namespace
}  // namespace pickcell
