// Disparity map, OF and EF (method.md §4) on hand-counted cases.
#include "matching/disparity.h"

#include <gtest/gtest.h>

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
