#include "segmentation/segment.h"

#include <gtest/gtest.h>

#include <map>

#include "test_maps.h"

namespace pickcell {
namespace {

class SegmentTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const PlateFit fit = fitPlate(test::emptyPlate(rows, cols, 1), params.plate);
        ASSERT_TRUE(fit.ok) << fit.message;
        plate = fit.model;
        // 0: free part; 1: free part; 2: a low part; 3: a part lying across part 2.
        scan = test::partScene(rows, cols,
                               {{20, 60, 20, 60, 3.0f},
                                {20, 80, 100, 140, 4.0f},
                                {110, 170, 30, 120, 2.0f},
                                {120, 150, 60, 150, 5.0f}},
                               2, &truth);
    }
    const int rows = 200, cols = 180;
    SegmentationParams params;
    PlateModel plate;
    RangeMap scan;
    std::vector<int> truth;
};

TEST_F(SegmentTest, EachPartIsOneClusterAndTheCoveredOneIsOccluded) {
    const SegmentationResult res = segment(scan, plate, params);
    ASSERT_TRUE(res.ok) << res.message;
    ASSERT_EQ(res.clusters.size(), 4u);
    std::map<int, int> part_of_cluster;
    for (std::size_t k = 0; k < res.clusters.size(); ++k) {
        const SegmentedCluster& cl = res.clusters[k];
        std::map<int, int> votes;
        for (CellIndex i : cl.cells) ++votes[truth[i]];
        ASSERT_EQ(votes.size(), 1u) << "cluster " << k << " mixes parts";
        const int part = votes.begin()->first;
        ASSERT_GE(part, 0) << "cluster " << k << " is plate";
        part_of_cluster[static_cast<int>(k)] = part;
        // Restoration gives back every visible cell of the part.
        const auto visible = std::count(truth.begin(), truth.end(), part);
        EXPECT_EQ(static_cast<long>(cl.cells.size()), visible) << "part " << part;
        EXPECT_LE(cl.filtered_cells.size(), cl.cells.size());
        const CellBox box = boundingBox(scan, cl.cells);
        EXPECT_EQ(cl.box.row_min, box.row_min);
        EXPECT_EQ(cl.box.col_max, box.col_max);
    }
    for (std::size_t k = 0; k < res.clusters.size(); ++k) {
        const SegmentedCluster& cl = res.clusters[k];
        const int part = part_of_cluster[static_cast<int>(k)];
        EXPECT_EQ(cl.selected, part != 2) << "part " << part;
        if (part == 2) {
            ASSERT_EQ(cl.occluded_by.size(), 1u);
            EXPECT_EQ(part_of_cluster[cl.occluded_by[0]], 3);
        }
        // Part 2 lies under part 3 only: a fragment of 3's cluster for the
        // matcher to join or not (here: another part, so not).
        if (part == 3) {
            ASSERT_EQ(cl.fragments.size(), 1u);
            EXPECT_EQ(part_of_cluster[cl.fragments[0]], 2);
        } else {
            EXPECT_TRUE(cl.fragments.empty()) << "part " << part;
        }
        EXPECT_EQ(cl.joined_into, -1);
    }
    EXPECT_EQ(res.counts.clusters, 4);
    EXPECT_EQ(res.counts.selected, 3);
    EXPECT_EQ(res.counts.occluded, 1);
    EXPECT_EQ(res.occlusions.size(), 1u);
    EXPECT_EQ(res.counts.valid_cells, rows * cols);
    EXPECT_GE(res.ms.total, res.ms.filter);
}

TEST_F(SegmentTest, EmptyPlateIsAValidOutcome) {
    const SegmentationResult res = segment(test::emptyPlate(rows, cols, 3), plate, params);
    EXPECT_TRUE(res.ok);
    EXPECT_TRUE(res.clusters.empty());
    EXPECT_EQ(res.counts.object_cells, 0);
}

TEST_F(SegmentTest, InvalidParamsFailNamingTheSection) {
    params.clustering.distance_mm = -1.0;
    const SegmentationResult res = segment(scan, plate, params);
    EXPECT_FALSE(res.ok);
    EXPECT_NE(res.message.find("clustering"), std::string::npos) << res.message;
    EXPECT_NE(res.message.find("distance_mm"), std::string::npos) << res.message;
}

}  // namespace
}  // namespace pickcell
