#include "segmentation/statistical_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "test_maps.h"

namespace pickcell {
namespace {

// O(n^2) reference: mean distance to the k nearest other points, +inf when
// fewer than k lie within max_search.
std::vector<double> bruteForceMeans(const RangeMap& map, const CellIndices& cells, int k,
                                    double max_search) {
    std::vector<double> out;
    std::vector<double> d;
    for (CellIndex q : cells) {
        d.clear();
        for (CellIndex p : cells) {
            if (p == q) continue;
            const double dx = map[p].x - map[q].x, dy = map[p].y - map[q].y,
                         dz = map[p].z - map[q].z;
            const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (dist <= max_search) d.push_back(dist);
        }
        if (static_cast<int>(d.size()) < k) {
            out.push_back(INFINITY);
            continue;
        }
        std::sort(d.begin(), d.end());
        double sum = 0;
        for (int i = 0; i < k; ++i) sum += d[i];
        out.push_back(sum / k);
    }
    return out;
}

// (seed, k, mirrored x, max_search_mm)
class KnnTest : public ::testing::TestWithParam<std::tuple<uint32_t, int, bool, double>> {};

TEST_P(KnnTest, MatchesBruteForce) {
    const auto [seed, k, mirrored, max_search] = GetParam();
    test::RandomGridSpec spec;
    spec.seed = seed;
    spec.mirrored_x = mirrored;
    spec.hole_ratio = 0.3;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices cells = validCells(map);
    const NeighbourDistances nd = meanNeighbourDistances(map, cells, k, max_search);
    ASSERT_TRUE(nd.ok);
    const std::vector<double> ref = bruteForceMeans(map, cells, k, max_search);
    int isolated = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (std::isinf(ref[i])) {
            ++isolated;
            EXPECT_TRUE(std::isinf(nd.d_mean[i])) << "cell " << cells[i];
        } else {
            EXPECT_NEAR(nd.d_mean[i], ref[i], 1e-4 * (1 + ref[i])) << "cell " << cells[i];
        }
    }
    EXPECT_EQ(nd.isolated, isolated);
    // The windows stay local: a bounded number of candidates per point for a given k.
    EXPECT_LT(nd.candidates, static_cast<long long>(cells.size()) * (6 * k + 60));
    // The SSE search (4 lanes) gives the same, bit for bit, as the widest this
    // CPU has (8 with AVX2): same windows, exact order statistics, exact sums.
    const NeighbourDistances sse = meanNeighbourDistances(map, cells, k, max_search, 1, 4);
    ASSERT_TRUE(sse.ok);
    EXPECT_EQ(sse.lanes, 4);
    EXPECT_EQ(sse.d_mean, nd.d_mean);
    EXPECT_EQ(sse.candidates, nd.candidates);
}

// Where the CPU has AVX2 the search runs on 8 lanes, and on a map of several
// chunks (windows widened, far guesses rescaled, selections falling back)
// gives what the 4-lane search gives, bit for bit.
TEST(Knn, EightLanesWhereAvailableSameAsFour) {
    if (neighbourSearchLanes() != 8) GTEST_SKIP() << "this CPU has no AVX2: only 4 lanes run";
    test::RandomGridSpec spec;
    spec.rows = 150, spec.cols = 200;
    spec.blobs = 40;
    spec.seed = 11;
    spec.hole_ratio = 0.2;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices cells = validCells(map);
    const NeighbourDistances eight = meanNeighbourDistances(map, cells, 20, 5.0, 1);
    const NeighbourDistances four = meanNeighbourDistances(map, cells, 20, 5.0, 1, 4);
    ASSERT_TRUE(eight.ok && four.ok);
    EXPECT_EQ(eight.lanes, 8);
    EXPECT_EQ(four.lanes, 4);
    EXPECT_EQ(eight.d_mean, four.d_mean);
    EXPECT_EQ(eight.candidates, four.candidates);
    EXPECT_EQ(eight.isolated, four.isolated);
}

// Fewer cells than k + 1 and no search limit: every cell is isolated (the
// window covers the whole set and can grow no further).
TEST(Knn, FewerPointsThanNeighboursWithoutLimit) {
    RangeMap map(3, 4);
    for (int c = 0; c < 3; ++c) map.at(1, c) = {0.2f * c, 0.1f, 1.0f};
    const NeighbourDistances nd =
        meanNeighbourDistances(map, validCells(map), 5, std::numeric_limits<double>::infinity());
    ASSERT_TRUE(nd.ok);
    ASSERT_EQ(nd.d_mean.size(), 3u);
    for (float d : nd.d_mean) EXPECT_TRUE(std::isinf(d));
    EXPECT_EQ(nd.isolated, 3);
}

// The cells run in fixed chunks of 4 096, so a map of several chunks gives
// the same d_mean, bit for bit, on 1 and on 2 threads, and still the brute
// force's.
TEST(Knn, SameResultOnOneAndTwoThreads) {
    test::RandomGridSpec spec;
    spec.rows = 150, spec.cols = 200;  // about 25 000 cells: 6 chunks
    spec.blobs = 40;
    spec.seed = 7;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices cells = validCells(map);
    ASSERT_GT(cells.size(), 4u * 4096u);
    const NeighbourDistances one = meanNeighbourDistances(map, cells, 20, 5.0, 1);
    const NeighbourDistances two = meanNeighbourDistances(map, cells, 20, 5.0, 2);
    ASSERT_TRUE(one.ok && two.ok);
    EXPECT_EQ(one.d_mean, two.d_mean);
    EXPECT_EQ(one.candidates, two.candidates);
    EXPECT_EQ(one.isolated, two.isolated);
    const std::vector<double> ref = bruteForceMeans(map, cells, 20, 5.0);
    for (std::size_t i = 0; i < cells.size(); i += 97) {
        if (std::isinf(ref[i])) {
            EXPECT_TRUE(std::isinf(two.d_mean[i])) << "cell " << cells[i];
        } else {
            EXPECT_NEAR(two.d_mean[i], ref[i], 1e-4 * (1 + ref[i])) << "cell " << cells[i];
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
    RandomGrids, KnnTest,
    ::testing::Values(std::make_tuple(1u, 20, false, 5.0), std::make_tuple(2u, 20, true, 5.0),
                      std::make_tuple(3u, 8, false, 5.0), std::make_tuple(4u, 1, false, 5.0),
                      std::make_tuple(5u, 50, true, 5.0), std::make_tuple(6u, 20, false, 0.5),
                      std::make_tuple(7u, 12, true, 0.35)));

TEST(DistanceStats, PeakMuAndAreaSigma) {
    // 700 values at 1.0, 200 spread over (1, 2), 100 at 5.0: the peak holds 1.0, the
    // 68.27 % point lies inside the first bin's mass.
    std::vector<float> d(700, 1.0f);
    for (int i = 0; i < 200; ++i) d.push_back(1.0f + (i + 0.5f) / 200.0f);
    d.insert(d.end(), 100, 5.0f);
    d.push_back(INFINITY);  // isolated points are not in the histogram
    FilterParams p;
    p.histogram_bins = 400;  // bin width 0.01 mm
    p.alpha = 2.0;
    const DistanceStats s = distanceStats(d, p);
    ASSERT_TRUE(s.ok);
    EXPECT_DOUBLE_EQ(s.min, 1.0);
    EXPECT_DOUBLE_EQ(s.max, 5.0);
    EXPECT_NEAR(s.bin_width, 0.01, 1e-12);
    EXPECT_NEAR(s.mu, 1.005, 1e-9);  // centre of bin 0
    // Bin 0 = [1.00, 1.01) holds the 700 ones and the spread values 1.0025, 1.0075:
    // 702 of 1000. The 68.27 % point interpolates inside it: 1 + 682.7 / 702 * 0.01.
    ASSERT_EQ(s.histogram[0], 702);
    EXPECT_NEAR(s.q6827, 1.0 + 682.7 / 702.0 * 0.01, 1e-6);
    EXPECT_NEAR(s.sigma, s.q6827 - 1.005, 1e-12);
    EXPECT_NEAR(s.threshold, 1.005 + 2.0 * s.sigma, 1e-12);

    p.mu = "min";
    const DistanceStats m = distanceStats(d, p);
    EXPECT_DOUBLE_EQ(m.mu, 1.0);
    EXPECT_NEAR(m.sigma, 682.7 / 702.0 * 0.01, 1e-6);
    EXPECT_NEAR(m.threshold, 1.0 + 2.0 * m.sigma, 1e-9);
}

TEST(DistanceStats, QuantileWithinOneBinOfSortedData) {
    std::mt19937 rng(11);
    std::gamma_distribution<float> g(2.0f, 0.1f);
    std::vector<float> d(5000);
    for (float& v : d) v = 0.3f + g(rng);
    FilterParams p;
    const DistanceStats s = distanceStats(d, p);
    std::vector<float> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    const double q = sorted[static_cast<std::size_t>(std::ceil(0.6827 * d.size())) - 1];
    EXPECT_NEAR(s.q6827, q, s.bin_width);
    // The peak of a gamma(2, 0.1) density is at 0.3 + 0.1; a 5000-sample histogram of
    // 1024 bins is noisy, so only its neighbourhood is asserted.
    EXPECT_NEAR(s.mu, 0.4, 0.08);
}

TEST(DistanceStats, NoFiniteValueFails) {
    const DistanceStats s = distanceStats({INFINITY, INFINITY}, FilterParams{});
    EXPECT_FALSE(s.ok);
}

TEST(StatisticalFilter, RemovesSparseTransitionPoints) {
    // A dense plate patch plus sparse cells (every 4th) between two dense patches.
    RangeMap map(40, 60);
    test::fillBox(map, 0, 39, 0, 24, 2.0f);
    test::fillBox(map, 0, 39, 36, 59, 2.0f);
    for (int r = 0; r < 40; r += 4) {
        for (int c = 26; c < 35; c += 4) map.at(r, c) = {c * 0.1f, r * 0.1f, 2.0f};
    }
    FilterParams p;
    p.alpha = 1.0;
    const CellIndices cells = validCells(map);
    const FilterResult f = statisticalFilter(map, cells, p);
    ASSERT_TRUE(f.ok);
    for (CellIndex i : f.kept) {
        const int c = map.colOf(i);
        EXPECT_TRUE(c <= 24 || c >= 36) << "sparse cell kept at column " << c;
    }
    // Dense interiors survive: at least the patches minus a border of 3 cells.
    EXPECT_GE(f.kept.size(), 2u * 34 * 19);
    EXPECT_EQ(f.removed + static_cast<int>(f.kept.size()), static_cast<int>(cells.size()));

    p.enabled = false;
    EXPECT_EQ(statisticalFilter(map, cells, p).kept, cells);
}

}  // namespace
}  // namespace pickcell
