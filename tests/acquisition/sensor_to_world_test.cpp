// The block-wise conversion (mapProfiles) against the reference toRangeMap(), and the
// per-column correction file.
#include "calibration/sensor_to_world.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "core/error.h"
#include "tests/acquisition/synthetic_scan.h"

namespace pickcell::test {
namespace {

// Block by block, in any block size, into one map: bit-identical to the whole-scan reference,
// missing cells (NaN in x, y and z) included.
TEST(MapProfiles, BlockwiseEqualsToRangeMapBitForBit) {
    SyntheticScanSpec spec;
    spec.rows = 300;
    spec.cols = 200;
    Recording rec = syntheticScan(spec);
    rec.missing_value = 7;  // not 0: the missing value comes from the camera
    for (std::size_t i = 0; i < rec.raw.size(); i += 13) rec.raw[i] = 7;
    rec.sensor_to_world.x = {0.137, -12.3};
    rec.sensor_to_world.z = {0.0625, -3.1};
    const RangeMap want = toRangeMap(rec);
    const CellMapping m = cellMapping(rec.sensor_to_world, rec.cols, rec.missing_value);
    for (int block : {1, 64, 300}) {
        RangeMap got(rec.rows, rec.cols);
        got.row_info = rec.row_info;
        for (int r0 = 0; r0 < rec.rows; r0 += block) {
            const int n = std::min(block, rec.rows - r0);
            const std::size_t at = static_cast<std::size_t>(r0) * rec.cols;
            mapProfiles(m, &rec.raw[at], &rec.row_info[r0], n, &got.cells()[at]);
        }
        EXPECT_TRUE(identical(got, want)) << "blocks of " << block;
    }
}

std::string writeFile(const std::string& name, const std::string& text) {
    const std::string path = testing::TempDir() + name + "-" + std::to_string(getpid());
    std::ofstream(path) << text;
    return path;
}

TEST(ColumnCorrection, AppliesPerSensorColumnFromTheRoiOffset) {
    const std::string path = writeFile("dz-ok", "# comment\n0.5\n\n-0.25\n  1e-3\n2\n");
    const ColumnCorrection c = loadColumnCorrection(path);
    std::remove(path.c_str());
    ASSERT_EQ(c.z_offset_mm, (std::vector<double>{0.5, -0.25, 1e-3, 2.0}));

    SensorToWorld s;
    s.x = {0.1, 5.0};
    s.z = {0.5, 1.0};
    const CellMapping m = cellMapping(s, 2, 0, c, 1);  // ROI: sensor columns 1 and 2
    const uint16_t raw[4] = {10, 0, 0, 20};
    const RowInfo rows[2] = {{3.5, 0.0, 0}, {4.5, 0.0, 0}};
    Point3f out[4];
    mapProfiles(m, raw, rows, 2, out);
    EXPECT_FLOAT_EQ(out[0].z, 1.0f + 5.0f - 0.25f);
    EXPECT_FLOAT_EQ(out[0].x, 5.0f);
    EXPECT_FLOAT_EQ(out[0].y, 3.5f);
    EXPECT_FALSE(out[1].valid());
    EXPECT_TRUE(std::isnan(out[1].x) && std::isnan(out[1].y));
    EXPECT_FALSE(out[2].valid());
    EXPECT_FLOAT_EQ(out[3].z, 1.0f + 10.0f + 1e-3f);
    EXPECT_FLOAT_EQ(out[3].x, 5.1f);
    EXPECT_FLOAT_EQ(out[3].y, 4.5f);
}

TEST(ColumnCorrection, BadFilesAreNamedWithTheLine) {
    const std::string bad = writeFile("dz-bad", "0.1\n0.2 mm\n");
    try {
        loadColumnCorrection(bad);
        ADD_FAILURE() << "no error";
    } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("line 2 ('0.2 mm') is not one finite z offset"),
                  std::string::npos)
            << e.what();
    }
    std::remove(bad.c_str());
    const std::string empty = writeFile("dz-empty", "# nothing\n");
    EXPECT_THROW(loadColumnCorrection(empty), FileError);
    std::remove(empty.c_str());
    const std::string nan = writeFile("dz-nan", "nan\n");
    EXPECT_THROW(loadColumnCorrection(nan), FileError);
    std::remove(nan.c_str());
    EXPECT_THROW(loadColumnCorrection("/nonexistent/dz.txt"), FileError);
}

}  // namespace
}  // namespace pickcell::test
