#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <set>

#include "core/cloud_io.h"
#include "core/error.h"
#include "tests/core/test_recording.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

class ExportFiles : public testing::TempDirTest {
  protected:
};

TEST_F(ExportFiles, OrganisedPcdRoundTripsExactly) {
    const RangeMap map = toRangeMap(testing::makeRecording());
    savePcd(map, path("m.pcd"));
    const RangeMap back = loadOrganisedPcd(path("m.pcd"));
    ASSERT_EQ(back.rows(), map.rows());
    ASSERT_EQ(back.cols(), map.cols());
    for (std::size_t i = 0; i < map.size(); ++i) {
        ASSERT_EQ(back[i].valid(), map[i].valid()) << i;
        if (!map[i].valid()) continue;
        ASSERT_EQ(back[i].x, map[i].x);
        ASSERT_EQ(back[i].y, map[i].y);
        ASSERT_EQ(back[i].z, map[i].z);
    }
}

TEST_F(ExportFiles, PlyColoursEachClusterDistinctly) {
    const RangeMap map = toRangeMap(testing::makeRecording());
    const CellIndices valid = validCells(map);
    const std::vector<CellIndices> clusters = {
        CellIndices(valid.begin(), valid.begin() + 100),
        CellIndices(valid.begin() + 100, valid.begin() + 250),
        CellIndices(valid.begin() + 250, valid.begin() + 260)};
    savePly(map, clusters, path("c.ply"));
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    ASSERT_EQ(pcl::io::loadPLYFile(path("c.ply"), cloud), 0);
    ASSERT_EQ(cloud.size(), 260u);
    EXPECT_FLOAT_EQ(cloud[120].x, map[valid[120]].x);
    EXPECT_FLOAT_EQ(cloud[120].z, map[valid[120]].z);
    std::set<uint32_t> colours;
    for (std::size_t k : {0, 150, 255}) colours.insert(cloud[k].rgba & 0xFFFFFFu);
    EXPECT_EQ(colours.size(), 3u);
    EXPECT_EQ(cloud[0].rgba, cloud[99].rgba);  // one colour within a cluster
}

TEST_F(ExportFiles, PlyOfWholeMapHasEveryValidPoint) {
    const RangeMap map = toRangeMap(testing::makeRecording());
    savePly(map, {}, path("all.ply"));
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    ASSERT_EQ(pcl::io::loadPLYFile(path("all.ply"), cloud), 0);
    EXPECT_EQ(cloud.size(), countValid(map));
}

TEST_F(ExportFiles, EmptyInputIsRefused) {
    EXPECT_THROW(savePly(RangeMap(3, 3), {}, path("e.ply")), FileError);
    EXPECT_THROW(savePcd(RangeMap(), path("e.pcd")), FileError);
    EXPECT_THROW(savePcd(toRangeMap(testing::makeRecording()), "/nonexistent-dir/x.pcd"),
                 FileError);
}

}  // namespace
}  // namespace pickcell
