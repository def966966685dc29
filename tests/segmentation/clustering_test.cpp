#include "segmentation/clustering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>

#include "segmentation/union_find.h"
#include "test_maps.h"

namespace pickcell {
namespace {

// O(n^2) single linkage cut at d: components of the "closer than d" graph, each
// sorted, in the order of their first cell; min_points applied afterwards.
std::vector<CellIndices> bruteForceClusters(const RangeMap& map, const CellIndices& cells,
                                            const ClusteringParams& p) {
    UnionFind uf(cells.size());
    const double d2 = p.distance_mm * p.distance_mm;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        for (std::size_t j = i + 1; j < cells.size(); ++j) {
            const Point3f &a = map[cells[i]], &b = map[cells[j]];
            const double dx = p.scale_x * (a.x - b.x), dy = p.scale_y * (a.y - b.y),
                         dz = p.scale_z * (a.z - b.z);
            if (dx * dx + dy * dy + dz * dz < d2) uf.unite(i, j);
        }
    }
    std::vector<CellIndices> by_root(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) by_root[uf.find(i)].push_back(cells[i]);
    std::vector<CellIndices> out;
    for (CellIndices& c : by_root) {
        if (!c.empty() && static_cast<int>(c.size()) >= p.min_points) out.push_back(c);
    }
    std::sort(out.begin(), out.end());  // by first cell (cells are sorted)
    return out;
}

// (seed, distance, scale_z, min_points)
class ClusteringTest : public ::testing::TestWithParam<std::tuple<uint32_t, double, double, int>> {
};

TEST_P(ClusteringTest, MatchesBruteForceSingleLinkage) {
    const auto [seed, distance, scale_z, min_points] = GetParam();
    test::RandomGridSpec spec;
    spec.seed = seed;
    spec.hole_ratio = 0.45;  // many gaps, so components are many and irregular
    spec.mirrored_x = seed % 2 == 0;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices cells = validCells(map);
    ClusteringParams p;
    p.distance_mm = distance;
    p.scale_z = scale_z;
    p.scale_x = seed % 3 == 0 ? 0.7 : 1.0;
    p.min_points = min_points;
    const Clustering got = euclideanClusters(map, cells, p);
    ASSERT_TRUE(got.ok);
    const std::vector<CellIndices> want = bruteForceClusters(map, cells, p);
    ASSERT_GT(want.size(), 1u);
    EXPECT_EQ(got.clusters, want);
    std::size_t in_clusters = 0;
    for (const auto& c : want) in_clusters += c.size();
    EXPECT_EQ(static_cast<std::size_t>(got.noise_points), cells.size() - in_clusters);
}

INSTANTIATE_TEST_SUITE_P(
    RandomGrids, ClusteringTest,
    ::testing::Values(std::make_tuple(1u, 0.25, 1.0, 1), std::make_tuple(2u, 0.3, 1.0, 1),
                      std::make_tuple(3u, 0.45, 1.0, 5), std::make_tuple(4u, 0.32, 0.2, 1),
                      std::make_tuple(5u, 0.22, 3.0, 1), std::make_tuple(6u, 1.2, 1.0, 20),
                      std::make_tuple(9u, 0.35, 0.5, 3)));

TEST(Clustering, StepSeparatesAndMinPointsDropsNoise) {
    RangeMap map(20, 40);
    test::fillBox(map, 0, 19, 0, 19, 1.0f);
    test::fillBox(map, 0, 19, 20, 39, 3.0f);  // a 2 mm step: adjacent in the grid, apart in 3D
    map.at(10, 10).z = 1.6f;                  // a lone spike: its own component
    ClusteringParams p;
    p.distance_mm = 0.5;
    p.min_points = 2;
    const Clustering c = euclideanClusters(map, validCells(map), p);
    ASSERT_EQ(c.clusters.size(), 2u);
    EXPECT_EQ(c.clusters[0].size(), 20u * 20 - 1);
    EXPECT_EQ(c.clusters[1].size(), 20u * 20);
    EXPECT_EQ(c.noise_clusters, 1);
    EXPECT_EQ(c.noise_points, 1);
    // g-RBNN: a small z weight makes the step "close", joining both halves.
    p.scale_z = 0.2;
    EXPECT_EQ(euclideanClusters(map, validCells(map), p).clusters.size(), 1u);
}

// The cells need not be sorted or distinct (the search sorts a copy then):
// same clusters, and the same labels even with a cell listed twice.
TEST(Clustering, CellOrderAndDuplicatesDoNotMatter) {
    test::RandomGridSpec spec;
    spec.seed = 7;
    spec.hole_ratio = 0.45;
    const RangeMap map = test::randomGrid(spec);
    const CellIndices sorted = validCells(map);
    CellIndices shuffled = sorted;
    std::mt19937 rng(7);
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    ClusteringParams p;
    p.distance_mm = 0.3;
    p.min_points = 1;
    const Clustering want = euclideanClusters(map, sorted, p);
    ASSERT_GT(want.clusters.size(), 1u);
    EXPECT_EQ(euclideanClusters(map, shuffled, p).clusters, want.clusters);
    const std::vector<int32_t> labels = componentLabels(map, sorted, p);
    shuffled.insert(shuffled.end(), sorted.begin(), sorted.begin() + sorted.size() / 3);
    EXPECT_EQ(componentLabels(map, shuffled, p), labels);
}

}  // namespace
}  // namespace pickcell
