// The real SICK height map: a plate carrying separate shapes (method.md §2-3 on
// third-party data). The plate is fitted from the scan itself: no empty scan
// exists, and the plate is its dominant plane (46 % of the valid cells).
#include <gtest/gtest.h>

#include "core/cloud_io.h"
#include "segmentation/segment.h"

namespace pickcell {
namespace {

// Bounding boxes (rows, cols) of the shapes, read off a label image of this
// segmentation and checked against the height image: 5 bars (fan, top left),
// 4 perforated squares (top right), a ramp carrying 2 domes and a square
// (bottom left), dome, crescent, disc, square, triangle, star (bottom right).
struct Shape {
    const char* name;
    CellBox box;
};
const Shape kShapes[] = {
    {"square with round hole", {41, 213, 350, 514}},
    {"square with two holes", {41, 214, 538, 703}},
    {"bar 1 (horizontal)", {103, 130, 173, 315}},
    {"bar 2", {138, 217, 160, 300}},
    {"bar 3", {172, 294, 137, 254}},
    {"bar 4", {196, 341, 106, 182}},
    {"bar 5 (vertical)", {209, 358, 71, 99}},
    {"square with triangle holes", {240, 413, 352, 517}},
    {"square with four holes", {242, 415, 539, 703}},
    {"ramp", {430, 726, 55, 327}},
    {"dome on ramp (left)", {455, 552, 82, 175}},
    {"dome on ramp (right)", {460, 548, 219, 301}},
    {"crescent", {482, 549, 491, 584}},
    {"disc", {482, 572, 614, 699}},
    {"dome", {482, 576, 376, 468}},
    {"square on ramp", {595, 695, 100, 193}},
    {"triangle", {615, 702, 506, 576}},
    {"star", {621, 711, 620, 702}},
    {"square", {622, 707, 384, 466}},
};

bool near(const CellBox& a, const CellBox& b, int tol) {
    return std::abs(a.row_min - b.row_min) <= tol && std::abs(a.row_max - b.row_max) <= tol &&
           std::abs(a.col_min - b.col_min) <= tol && std::abs(a.col_max - b.col_max) <= tol;
}

TEST(SickBlobFeatures, EveryShapeIsOneCluster) {
    const RangeMap map =
        toRangeMap(loadSickJson(PICKCELL_SHARED_DATA "/sick_blob_features/image.json"));
    ASSERT_EQ(map.rows(), 770);
    ASSERT_EQ(map.cols(), 744);
    SegmentationParams params;
    params.plate.min_inlier_ratio = 0.3;
    const PlateFit fit = fitPlate(map, params.plate);
    ASSERT_TRUE(fit.ok) << fit.message;
    EXPECT_NEAR(fit.model.offset_mm / fit.model.normal[2], 200.8, 0.2);

    const SegmentationResult res = segment(map, fit.model, params);
    ASSERT_TRUE(res.ok) << res.message;
    constexpr int kCount = sizeof(kShapes) / sizeof(kShapes[0]);
    ASSERT_EQ(static_cast<int>(res.clusters.size()), kCount);
    // One-to-one: each shape's box is matched by exactly one cluster and vice versa
    // (a merged pair or a split shape would change a box by far more than 6 cells).
    std::vector<int> matched(kCount, 0);
    for (const SegmentedCluster& cl : res.clusters) {
        int hits = 0;
        for (int s = 0; s < kCount; ++s) {
            if (near(cl.box, kShapes[s].box, 6)) {
                ++hits;
                ++matched[s];
            }
        }
        EXPECT_EQ(hits, 1) << "cluster box rows " << cl.box.row_min << "-" << cl.box.row_max
                           << " cols " << cl.box.col_min << "-" << cl.box.col_max;
    }
    for (int s = 0; s < kCount; ++s) EXPECT_EQ(matched[s], 1) << kShapes[s].name;
    // Only the ramp lies under other clusters (the domes and the square on it).
    EXPECT_EQ(res.counts.selected, kCount - 1);
    for (const SegmentedCluster& cl : res.clusters) {
        EXPECT_EQ(cl.selected, !near(cl.box, kShapes[9].box, 6));
    }
}

}  // namespace
}  // namespace pickcell
