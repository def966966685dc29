// Disparity map, OF and EF (method.md §4) on hand-counted cases.
#include "matching/disparity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace pickcell {
namespace {

// A 30 x 30 map on a 1 mm grid; the cluster is the block of rows
// [r0, r0 + n) and cols [c0, c0 + n) at height z.
struct Fixture {
    RangeMap map{30, 30};
    CellIndices cells;
    ClusterView view;
    Fixture(int r0, int c0, int n, float z) {
        map.grid = {0.0, 1.0, 0.0, 1.0};
        for (int r = r0; r < r0 + n; ++r) {
            for (int c = c0; c < c0 + n; ++c) {
                map.at(r, c) = {float(c), float(r), z};
                cells.push_back(map.index(r, c));
            }
        }
        MatchingParams p;
        p.crop_margin_mm = 0.0;
        view = makeClusterView(map, cells, p);
    }
};

std::vector<Eigen::Vector3f> block(int r0, int c0, int n, float z) {
    std::vector<Eigen::Vector3f> out;
    for (int r = r0; r < r0 + n; ++r) {
        for (int c = c0; c < c0 + n; ++c) out.emplace_back(float(c), float(r), z);
    }
    return out;
}

TEST(DisparityTest, IdenticalSurfacesOverlapFully) {
    Fixture f(5, 5, 10, 2.0f);
    ASSERT_TRUE(f.view.ok);
    const DisparityMap dm =
        computeDisparity(block(5, 5, 10, 2.0f), Eigen::Isometry3d::Identity(), f.view);
    ASSERT_TRUE(dm.ok) << dm.message;
    EXPECT_EQ(dm.rows, 10);
    EXPECT_EQ(dm.cols, 10);
    EXPECT_EQ(dm.n_valid, 100);
    EXPECT_EQ(dm.n_inf + dm.n_nan, 0);
    EXPECT_DOUBLE_EQ(dm.overlap_percent, 100.0);
    EXPECT_DOUBLE_EQ(dm.error_mm, 0.0);
}

TEST(DisparityTest, ShiftedTemplateCountsInfCellsOfBothSides) {
    Fixture f(5, 5, 10, 1.0f);
    // Template 2 columns to the right and 0.5 mm higher: 80 shared cells,
    // 20 template-only, 20 cluster-only on a 10 x 12 footprint, no NaN.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);
    const DisparityMap dm = computeDisparity(block(5, 5, 10, 1.0f), T, f.view);
    EXPECT_EQ(dm.rows * dm.cols, 120);
    EXPECT_EQ(dm.n_valid, 80);
    EXPECT_EQ(dm.n_inf, 40);
    EXPECT_EQ(dm.n_nan, 0);
    EXPECT_NEAR(dm.overlap_percent, 100.0 * (1.0 - 40.0 / 120.0), 1e-9);
    EXPECT_NEAR(dm.error_mm, 0.5, 1e-6);
    int t_only = 0;
    for (auto c : dm.cells) t_only += c == DisparityMap::Cell::kTemplateOnly;
    EXPECT_EQ(t_only, 20);
}

TEST(DisparityTest, DiagonalShiftLeavesNaNCellsOutOfTheDenominator) {
    Fixture f(0, 0, 10, 1.0f);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(5.0, 5.0, 0.0);
    const DisparityMap dm = computeDisparity(block(0, 0, 10, 1.0f), T, f.view);
    // 15 x 15 footprint: 25 shared, 150 Inf, 50 NaN -> OF = 100 (1 - 150 / 175).
    EXPECT_EQ(dm.rows * dm.cols, 225);
    EXPECT_EQ(dm.n_valid, 25);
    EXPECT_EQ(dm.n_inf, 150);
    EXPECT_EQ(dm.n_nan, 50);
    EXPECT_NEAR(dm.overlap_percent, 100.0 * (1.0 - 150.0 / 175.0), 1e-9);
    EXPECT_NEAR(dm.error_mm, 0.0, 1e-9);
}

TEST(DisparityTest, IsolatedTemplateHolesAreSamplingNotMissingSurface) {
    Fixture f(5, 5, 10, 1.0f);
    std::vector<Eigen::Vector3f> t = block(5, 5, 10, 1.0f);
    t.erase(t.begin() + 44);  // an interior cell with 8 filled neighbours
    const DisparityMap dm = computeDisparity(t, Eigen::Isometry3d::Identity(), f.view);
    EXPECT_EQ(dm.n_inf, 0);
    EXPECT_DOUBLE_EQ(dm.overlap_percent, 100.0);
}

// A template grid turned against the scene's leaves a lattice of holes with
// 4 filled neighbours each (here a checkerboard): sampling too, filled.
TEST(DisparityTest, ALatticeOfHolesWithFourNeighboursIsFilled) {
    Fixture f(5, 5, 10, 1.0f);
    std::vector<Eigen::Vector3f> t;
    int border_holes = 0;  // the raster's outer ring is never filled
    for (const Eigen::Vector3f& p : block(5, 5, 10, 1.0f)) {
        const int r = static_cast<int>(p.y()), c = static_cast<int>(p.x());
        if ((r + c) % 2 == 0) {
            border_holes += r == 5 || r == 14 || c == 5 || c == 14;
            continue;
        }
        t.push_back(p);
    }
    const DisparityMap dm = computeDisparity(t, Eigen::Isometry3d::Identity(), f.view);
    EXPECT_EQ(dm.n_inf, border_holes);
    EXPECT_EQ(dm.n_valid, 100 - border_holes);
    EXPECT_NEAR(dm.error_mm, 0.0, 1e-6);
}

// Rasterised onto the scene's grid, a template's top can lack its sample in
// cells where points of a lower face under it fall: those points are hidden
// under the top (MatchingParams::hidden_step_mm), and their cells are filled
// from the neighbours, not compared at the lower face's height.
TEST(DisparityTest, PointsHiddenUnderTheTemplatesTopAreNotCompared) {
    Fixture f(5, 5, 10, 10.0f);
    std::vector<Eigen::Vector3f> t;
    for (const Eigen::Vector3f& p : block(5, 5, 10, 10.0f)) {
        const int r = static_cast<int>(p.y()), c = static_cast<int>(p.x());
        // One hidden point at (7, 7), a patch of 2 x 3 at rows 10-11, cols 9-11
        // (its middle column has as many of the patch around it as of the top).
        const bool hidden = (r == 7 && c == 7) || (r >= 10 && r <= 11 && c >= 9 && c <= 11);
        t.emplace_back(p.x(), p.y(), hidden ? 2.0f : 10.0f);
    }
    const DisparityMap dm = computeDisparity(t, Eigen::Isometry3d::Identity(), f.view);
    EXPECT_EQ(dm.n_valid, 100);
    EXPECT_NEAR(dm.error_mm, 0.0, 1e-6);
    // Off, those 7 cells compare the lower face with the top: dz = -8.
    ClusterView off = f.view;
    off.hidden_step_mm = 0.0;
    const DisparityMap raw = computeDisparity(t, Eigen::Isometry3d::Identity(), off);
    EXPECT_NEAR(raw.error_mm, std::sqrt(7 * 64.0 / 100.0), 1e-5);
}

// The lower side of a true step keeps its heights: a cell beside the wall
// has at most 3 neighbours on the upper side.
TEST(DisparityTest, TheLowerSideOfAStepIsNoHiddenPoint) {
    RangeMap map(30, 30);
    map.grid = {0.0, 1.0, 0.0, 1.0};
    CellIndices cells;
    std::vector<Eigen::Vector3f> t;
    for (int r = 5; r < 15; ++r) {
        for (int c = 5; c < 15; ++c) {
            const float z = c < 10 ? 10.0f : 2.0f;
            map.at(r, c) = {float(c), float(r), z};
            cells.push_back(map.index(r, c));
            t.emplace_back(float(c), float(r), z);
        }
    }
    MatchingParams p;
    p.crop_margin_mm = 0.0;
    const ClusterView view = makeClusterView(map, cells, p);
    const DisparityMap dm = computeDisparity(t, Eigen::Isometry3d::Identity(), view);
    EXPECT_EQ(dm.n_valid, 100);
    EXPECT_NEAR(dm.error_mm, 0.0, 1e-6);
}

TEST(DisparityTest, WritesAColourPngWithScale) {
    Fixture f(5, 5, 10, 1.0f);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(2.0, 1.0, 0.3);
    const DisparityMap dm = computeDisparity(block(5, 5, 10, 1.0f), T, f.view);
    const std::string path = ::testing::TempDir() + "/disparity_test.png";
    writeDisparityPng(dm, path);
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.type(), CV_8UC3);
    EXPECT_GT(image.cols, image.rows);  // the scale bar is to the right
    std::remove(path.c_str());
    EXPECT_THROW(writeDisparityPng(dm, "/nonexistent-dir/x.png"), FileError);
}

TEST(DisparityTest, UnusableClusterIsReported) {
    const DisparityMap dm =
        computeDisparity(block(0, 0, 3, 1.0f), Eigen::Isometry3d::Identity(), ClusterView{});
    EXPECT_FALSE(dm.ok);
    EXPECT_EQ(dm.overlap_percent, 0.0);
}

}  // namespace
}  // namespace pickcell
