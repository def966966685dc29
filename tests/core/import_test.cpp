// Import of range data from other sensors: organised PCD, 16-bit height maps,
// SICK AppEngine JSON. Values are checked against independent decodes.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/base64.h"
#include "core/cloud_io.h"
#include "core/error.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

const std::string kData = PICKCELL_SHARED_DATA;

class ImportFiles : public testing::TempDirTest {
  protected:
};

template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const FileError& e) {
        return e.what();
    }
    return "no error";
}

pcl::PointCloud<pcl::PointXYZ> smallOrganisedCloud() {
    pcl::PointCloud<pcl::PointXYZ> cloud(4, 3);  // width 4, height 3
    for (uint32_t r = 0; r < 3; ++r) {
        for (uint32_t c = 0; c < 4; ++c)
            cloud.at(c, r) = pcl::PointXYZ(0.5f * c, 0.25f * r, 1.f + c * r);
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    cloud.at(1, 2) = pcl::PointXYZ(nan, nan, nan);
    cloud.is_dense = false;
    return cloud;
}

void expectSmallCloud(const RangeMap& map, double unit_to_mm) {
    ASSERT_EQ(map.rows(), 3);
    ASSERT_EQ(map.cols(), 4);
    EXPECT_EQ(countValid(map), 11u);
    EXPECT_FALSE(map.at(2, 1).valid());
    EXPECT_FLOAT_EQ(map.at(2, 3).x, float(1.5 * unit_to_mm));
    EXPECT_FLOAT_EQ(map.at(2, 3).y, float(0.5 * unit_to_mm));
    EXPECT_FLOAT_EQ(map.at(2, 3).z, float(7.0 * unit_to_mm));
    EXPECT_NEAR(map.grid.x_spacing_mm, 0.5 * unit_to_mm, 1e-6);
    EXPECT_NEAR(map.grid.y_spacing_mm, 0.25 * unit_to_mm, 1e-6);
}

TEST_F(ImportFiles, OrganisedPcdAsciiAndBinary) {
    const auto cloud = smallOrganisedCloud();
    ASSERT_EQ(pcl::io::savePCDFileASCII(path("a.pcd"), cloud), 0);
    ASSERT_EQ(pcl::io::savePCDFileBinary(path("b.pcd"), cloud), 0);
    ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path("c.pcd"), cloud), 0);
    expectSmallCloud(loadOrganisedPcd(path("a.pcd")), 1.0);
    expectSmallCloud(loadOrganisedPcd(path("b.pcd")), 1.0);
    expectSmallCloud(loadOrganisedPcd(path("c.pcd"), 1000.0), 1000.0);
}

TEST_F(ImportFiles, CorruptPcdIsRefused) {
    ASSERT_EQ(pcl::io::savePCDFileBinary(path("b.pcd"), smallOrganisedCloud()), 0);
    fs::resize_file(path("b.pcd"), fs::file_size(path("b.pcd")) - 20);
    EXPECT_NE(errorOf([&] { loadOrganisedPcd(path("b.pcd")); }).find("not a readable PCD"),
              std::string::npos);

    std::ofstream(path("junk.pcd")) << "VERSION 0.7\nFIELDS x y z\nthis is not a PCD\n";
    EXPECT_NE(errorOf([&] { loadOrganisedPcd(path("junk.pcd")); }).find("junk.pcd"),
              std::string::npos);
    // A header without FIELDS crashes PCL's own reader; pickcell must refuse it.
    std::ofstream(path("nofields.pcd")) << "not a pcd\n";
    EXPECT_NE(errorOf([&] { loadOrganisedPcd(path("nofields.pcd")); }).find("not a readable PCD"),
              std::string::npos);
    // ASCII data with fewer points than the header promises.
    std::ofstream(path("short.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                        "COUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n"
                                        "1 2 3\n";
    EXPECT_NE(errorOf([&] { loadOrganisedPcd(path("short.pcd")); }).find("short.pcd"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { loadOrganisedPcd(path("absent.pcd")); }).find("no such file"),
              std::string::npos);
}

TEST(Import, RealKinectScanFromPcl) {
    const std::string file = kData + "/pcl_milk/milk_cartoon_all_small_clorox.pcd";
    const RangeMap map = loadOrganisedPcd(file, 1000.0);
    ASSERT_EQ(map.cols(), 640);
    ASSERT_EQ(map.rows(), 480);
    // Independent count: PCL's own reader on the same file.
    pcl::PointCloud<pcl::PointXYZ> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(file, cloud), 0);
    std::size_t finite = 0;
    for (const auto& p : cloud) finite += std::isfinite(p.z) ? 1 : 0;
    EXPECT_EQ(countValid(map), finite);
    const pcl::PointXYZ& q = cloud.at(320, 240);
    ASSERT_TRUE(std::isfinite(q.z));
    EXPECT_FLOAT_EQ(map.at(240, 320).z, q.z * 1000.0f);
    // A Kinect at ~0.8 m: neighbouring pixels ~1.3 mm apart.
    EXPECT_GT(map.grid.x_spacing_mm, 0.5);
    EXPECT_LT(map.grid.x_spacing_mm, 3.0);
}

TEST(Import, UnorganisedPcdIsRefused) {
    const std::string err =
        errorOf([&] { loadOrganisedPcd(kData + "/pcl_milk/milk.pcd", 1000.0); });
    EXPECT_NE(err.find("not organised"), std::string::npos) << err;
}

TEST_F(ImportFiles, HeightMapPngAndPgm) {
    cv::Mat img(5, 6, CV_16UC1, cv::Scalar(0));
    img.at<uint16_t>(2, 3) = 1000;
    img.at<uint16_t>(4, 5) = 65535;
    ASSERT_TRUE(cv::imwrite(path("h.png"), img));
    ASSERT_TRUE(cv::imwrite(path("h.pgm"), img));
    HeightMapScale s;
    s.x = {0.2, -10.0};
    s.y = {0.5, 3.0};
    s.z = {0.01, 1.0};
    for (const char* name : {"h.png", "h.pgm"}) {
        const RangeMap map = loadHeightMapImage(path(name), s);
        ASSERT_EQ(map.rows(), 5);
        ASSERT_EQ(map.cols(), 6);
        EXPECT_EQ(countValid(map), 2u) << name;
        EXPECT_FLOAT_EQ(map.at(2, 3).x, -10.0f + 0.6f);
        EXPECT_FLOAT_EQ(map.at(2, 3).y, 4.0f);
        EXPECT_FLOAT_EQ(map.at(2, 3).z, 11.0f);
        EXPECT_FLOAT_EQ(map.at(4, 5).z, float(1.0 + 655.35));
    }
}

TEST_F(ImportFiles, BadHeightMapsAreRefused) {
    ASSERT_TRUE(cv::imwrite(path("rgb.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
    EXPECT_NE(errorOf([&] { loadHeightMapImage(path("rgb.png"), {}); }).find("16-bit"),
              std::string::npos);
    std::ofstream(path("bad.png")) << "\x89PNG\r\n\x1a\n garbage";
    EXPECT_NE(errorOf([&] { loadHeightMapImage(path("bad.png"), {}); }).find("cannot decode"),
              std::string::npos);
}

TEST(Import, SickBlobHeightMap) {
    const Recording rec = loadSickJson(kData + "/sick_blob_features/image.json");
    ASSERT_EQ(rec.cols, 744);
    ASSERT_EQ(rec.rows, 770);
    // Reference values from an independent decode (Python base64 + struct, little endian).
    EXPECT_EQ(rec.raw[385 * 744 + 372], 10298);
    EXPECT_EQ(*std::max_element(rec.raw.begin(), rec.raw.end()), 11192);
    const RangeMap map = toRangeMap(rec);
    EXPECT_EQ(countValid(map), 464786u);
    EXPECT_FLOAT_EQ(map.at(385, 372).z, float(10298 * 0.02));
    EXPECT_NEAR(map.at(385, 372).x, -73.939644 + 372 * 0.21585083, 1e-4);
    EXPECT_NEAR(map.at(385, 372).y, 385 * 0.20881914, 1e-4);
}

TEST(Import, SickBigEndianHeightMapWithEncoder) {
    const Recording rec = loadSickJson(kData + "/sick_highlow_keypad/image_4.json");
    ASSERT_EQ(rec.cols, 648);
    ASSERT_EQ(rec.rows, 500);
    EXPECT_EQ(*std::max_element(rec.raw.begin(), rec.raw.end()), 12457);  // big endian decoded
    EXPECT_EQ(rec.raw[112263], 12457);
    EXPECT_EQ(rec.row_info[0].encoder, 18728);
    EXPECT_EQ(rec.row_info[1].encoder, 18733);
    EXPECT_EQ(countValid(toRangeMap(rec)), 233239u);
}

TEST_F(ImportFiles, CorruptSickJsonIsRefused) {
    std::ifstream in(kData + "/sick_blob_features/image.json");
    const std::string good(std::istreambuf_iterator<char>(in), {});
    std::ofstream(path("trunc.json")) << good.substr(0, good.size() / 2);
    EXPECT_NE(errorOf([&] { loadSickJson(path("trunc.json")); }).find("not valid JSON"),
              std::string::npos);
    std::ofstream(path("empty.json")) << "[]";
    EXPECT_NE(errorOf([&] { loadSickJson(path("empty.json")); }).find("no uint16 'Image'"),
              std::string::npos);
    // A valid document whose pixel data is short by one element.
    std::string shortened = good;
    const std::size_t at = shortened.find("\"data\":\"");
    ASSERT_NE(at, std::string::npos);
    shortened.erase(at + 8, 4);  // 4 base64 symbols = 3 bytes fewer
    std::ofstream(path("short.json")) << shortened;
    EXPECT_NE(errorOf([&] { loadSickJson(path("short.json")); }).find("pixel data holds"),
              std::string::npos);
}

TEST(Base64, DecodesAndRejects) {
    EXPECT_EQ(*decodeBase64("TWFu"), (std::vector<uint8_t>{'M', 'a', 'n'}));
    EXPECT_EQ(*decodeBase64("TWE="), (std::vector<uint8_t>{'M', 'a'}));
    EXPECT_EQ(*decodeBase64("TQ=="), (std::vector<uint8_t>{'M'}));
    EXPECT_FALSE(decodeBase64("TWF"));                   // bad length
    EXPECT_FALSE(decodeBase64("TW#u"));                  // bad symbol
    EXPECT_FALSE(decodeBase64("TQ==TQ==").has_value());  // data after padding
}

TEST(Import, LoadRangeMapDispatchesByKind) {
    EXPECT_EQ(loadRangeMap(kData + "/sick_blob_features/image.json").cols(), 744);
    EXPECT_EQ(loadRangeMap(kData + "/pcl_milk/milk_cartoon_all_small_clorox.pcd", 1000.0).rows(),
              480);
    EXPECT_NE(errorOf([&] {
                  loadRangeMap(kData + "/sick_pointcloud_matching/data.ply");
              }).find("unknown kind"),
              std::string::npos);
}

}  // namespace
}  // namespace pickcell
