#include "segmentation/convexity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "segmentation/clustering.h"
#include "segmentation/segment.h"

namespace pickcell {
namespace {

// Two spherical caps (sphere radius 8 mm, 4 mm high, footprint radius 6.9 mm) 11 mm
// apart: in the height map they meet in a valley 1.8 mm high, so plain distance
// joins them. Plus a flat box 2 mm away, convex everywhere, that must stay whole.
// 0.01 mm noise, seeded.
RangeMap touchingDomes(std::vector<int>* truth) {
    std::mt19937 rng(5);
    std::normal_distribution<float> noise(0.0f, 0.01f);
    RangeMap map(200, 180);
    truth->assign(map.size(), -1);
    const double cx[2] = {6.5, 17.5}, cy = 7.0, R = 8.0, h = 4.0;  // sphere through the rim
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const double x = c * 0.1, y = r * 0.1;
            double z = 0.0;
            for (int k = 0; k < 2; ++k) {
                const double rho2 = std::pow(x - cx[k], 2) + std::pow(y - cy, 2);
                const double cap = std::sqrt(std::max(0.0, R * R - rho2)) - (R - h);
                if (cap > z) {
                    z = cap;
                    (*truth)[map.index(r, c)] = k;
                }
            }
            if (r >= 160 && r < 190 && c >= 20 && c < 70) {
                z = 3.0;
                (*truth)[map.index(r, c)] = 2;
            }
            map.at(r, c) = {static_cast<float>(x), static_cast<float>(y),
                            static_cast<float>(z) + noise(rng)};
        }
    }
    return map;
}

TEST(Convexity, SplitsTouchingDomesKeepsConvexParts) {
    std::vector<int> truth;
    const RangeMap map = touchingDomes(&truth);
    CellIndices object;
    for (CellIndex i = 0; i < static_cast<CellIndex>(map.size()); ++i) {
        if (map[i].z > 0.3f) object.push_back(i);
    }
    ClusteringParams metric;
    metric.distance_mm = 0.5;
    const Clustering joined = euclideanClusters(map, object, metric);
    ASSERT_EQ(joined.clusters.size(), 2u);  // the domes merged, the box apart

    ConvexityParams p;
    EXPECT_EQ(splitByConvexity(map, joined.clusters, metric, p).clusters, joined.clusters);
    p.enabled = true;
    const ConvexSplit split = splitByConvexity(map, joined.clusters, metric, p);
    ASSERT_TRUE(split.ok);
    ASSERT_EQ(split.clusters.size(), 3u);
    EXPECT_GT(split.cut_edges, 0);
    for (const CellIndices& piece : split.clusters) {
        int votes[3] = {0, 0, 0};
        for (CellIndex i : piece) ++votes[truth[i]];
        const int part = votes[0] >= votes[1] && votes[0] >= votes[2] ? 0
                         : votes[1] >= votes[2]                       ? 1
                                                                      : 2;
        // Pure up to the crease cells, whose normals straddle it.
        EXPECT_GE(votes[part], 0.99 * piece.size()) << "piece of part " << part;
    }
}

TEST(Convexity, SegmentRunsTheSplitWhenEnabled) {
    std::vector<int> truth;
    const RangeMap map = touchingDomes(&truth);
    PlateModel plate;  // z = 0 plane
    SegmentationParams params;
    params.clustering.distance_mm = 0.5;
    params.filter.enabled = false;
    const SegmentationResult off = segment(map, plate, params);
    ASSERT_TRUE(off.ok) << off.message;
    EXPECT_EQ(off.clusters.size(), 2u);
    params.convexity.enabled = true;
    const SegmentationResult on = segment(map, plate, params);
    ASSERT_TRUE(on.ok) << on.message;
    EXPECT_EQ(on.clusters.size(), 3u);
    EXPECT_GT(on.counts.convexity_cuts, 0);
}

}  // namespace
}  // namespace pickcell
