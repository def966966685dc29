#include "core/recording.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "core/error.h"
#include "tests/core/test_recording.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

class RecordingFiles : public testing::TempDirTest {
  protected:
    RecordingFiles() : TempDirTest(false) {}
    // Expects loadRecording to fail with a message containing `what`.
    void expectLoadError(const std::string& what) {
        try {
            loadRecording(dir_.string());
            FAIL() << "loading succeeded, expected an error containing '" << what << "'";
        } catch (const FileError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    }
};

TEST_F(RecordingFiles, RoundTripIsLossless) {
    const Recording rec = testing::makeRecording();
    saveRecording(rec, dir_.string());
    const Recording back = loadRecording(dir_.string());
    EXPECT_EQ(back.raw, rec.raw);
    ASSERT_EQ(back.row_info.size(), rec.row_info.size());
    for (std::size_t r = 0; r < rec.row_info.size(); ++r) {
        EXPECT_EQ(back.row_info[r].y_mm, rec.row_info[r].y_mm);  // exact, not near
        EXPECT_EQ(back.row_info[r].timestamp_s, rec.row_info[r].timestamp_s);
        EXPECT_EQ(back.row_info[r].encoder, rec.row_info[r].encoder);
    }
    EXPECT_EQ(back.sensor_to_world.x.scale, rec.sensor_to_world.x.scale);
    EXPECT_EQ(back.sensor_to_world.x.offset, rec.sensor_to_world.x.offset);
    EXPECT_EQ(back.sensor_to_world.z.scale, rec.sensor_to_world.z.scale);
    EXPECT_EQ(back.camera.serial, "12345678");
    EXPECT_EQ(back.camera.firmware, "3.1.2");
    EXPECT_EQ(back.scan.roi_offset, 64);
    EXPECT_EQ(back.scan.trigger, "encoder");
    EXPECT_FALSE(back.pickcell_version.empty());
    EXPECT_TRUE(identical(toRangeMap(back), toRangeMap(rec)));
}

TEST(Recording, CalibratedMapFollowsTheSidecar) {
    const Recording rec = testing::makeRecording();
    const RangeMap map = toRangeMap(rec);
    ASSERT_EQ(map.rows(), rec.rows);
    ASSERT_EQ(map.cols(), rec.cols);
    const int r = 5, c = 7;
    const uint16_t v = rec.raw[r * rec.cols + c];
    ASSERT_NE(v, 0);
    EXPECT_FLOAT_EQ(map.at(r, c).x, float(-12.345678901234567 + 0.1666666666666667 * c));
    EXPECT_FLOAT_EQ(map.at(r, c).y, float(rec.row_info[r].y_mm));
    EXPECT_FLOAT_EQ(map.at(r, c).z, float(-3.3 + 0.0625 * v));
    EXPECT_FALSE(map[0].valid());  // raw index 0 is missing (i % 11 == 0)
    EXPECT_EQ(countValid(map), rec.raw.size() - std::count(rec.raw.begin(), rec.raw.end(), 0));
}

TEST_F(RecordingFiles, MissingFolderIsAClearError) { expectLoadError("no such recording"); }

TEST_F(RecordingFiles, TruncatedImageIsRefused) {
    saveRecording(testing::makeRecording(), dir_.string());
    const fs::path png = dir_ / "range.png";
    fs::resize_file(png, fs::file_size(png) / 2);
    expectLoadError("corrupt or truncated");
}

TEST_F(RecordingFiles, ChangedPixelFailsTheChecksum) {
    Recording rec = testing::makeRecording();
    saveRecording(rec, dir_.string());
    rec.raw[100] ^= 1;
    const cv::Mat img(rec.rows, rec.cols, CV_16UC1, rec.raw.data());
    ASSERT_TRUE(cv::imwrite((dir_ / "range.png").string(), img));
    expectLoadError("checksum mismatch");
}

TEST_F(RecordingFiles, ImageOfWrongSizeIsRefused) {
    saveRecording(testing::makeRecording(), dir_.string());
    ASSERT_TRUE(cv::imwrite((dir_ / "range.png").string(), cv::Mat(3, 3, CV_16UC1, cv::Scalar(1))));
    expectLoadError("sidecar says 60x40");
}

TEST_F(RecordingFiles, SidecarErrorsNameTheKey) {
    saveRecording(testing::makeRecording(), dir_.string());
    const std::string good = read("recording.yaml");

    write("recording.yaml", std::regex_replace(good, std::regex("  rows: 40\n"), ""));
    expectLoadError("missing key 'raw.rows'");

    write("recording.yaml",
          std::regex_replace(good, std::regex("format_version: 1"), "format_version: 9"));
    expectLoadError("format_version 9 is not supported");

    write("recording.yaml",
          std::regex_replace(good, std::regex("roi_offset: 64"), "roi_offset: sixty"));
    expectLoadError("'scan.roi_offset' has a value of the wrong type");

    write("recording.yaml", good.substr(0, good.size() / 2));  // truncated sidecar
    expectLoadError("recording.yaml");

    write("recording.yaml", "[unbalanced");
    expectLoadError("not valid YAML");
}

TEST_F(RecordingFiles, RowListOfWrongLengthIsRefused) {
    saveRecording(testing::makeRecording(), dir_.string());
    const std::string good = read("recording.yaml");
    write("recording.yaml",
          std::regex_replace(good, std::regex("encoder: \\[1000, "), "encoder: ["));
    expectLoadError("'rows.encoder' has 39 entries, expected 40");
}

// A column correction travels with the recording: z of column c gains its
// entry, exactly after a round trip; a table that does not fit is refused.
TEST_F(RecordingFiles, ColumnTableShiftsZAndRoundTrips) {
    Recording rec = testing::makeRecording();
    const RangeMap plain = toRangeMap(rec);
    for (int c = 0; c < rec.cols; ++c) rec.sensor_to_world.z_column_offset_mm.push_back(0.01 * c);
    const RangeMap corrected = toRangeMap(rec);
    const int r = 5, c = 7;
    ASSERT_TRUE(corrected.at(r, c).valid());
    EXPECT_FLOAT_EQ(corrected.at(r, c).z, float(-3.3 + 0.0625 * rec.raw[r * rec.cols + c] + 0.07));
    EXPECT_EQ(corrected.at(r, c).x, plain.at(r, c).x);
    saveRecording(rec, dir_.string());
    const Recording back = loadRecording(dir_.string());
    EXPECT_EQ(back.sensor_to_world.z_column_offset_mm, rec.sensor_to_world.z_column_offset_mm);
    EXPECT_TRUE(identical(toRangeMap(back), corrected));

    const std::string good = read("recording.yaml");
    write("recording.yaml", std::regex_replace(good, std::regex("z_column_offset_mm: \\[0, "),
                                               "z_column_offset_mm: ["));
    expectLoadError("'sensor_to_world.z_column_offset_mm' has 59 entries, expected 60");
    write("recording.yaml", std::regex_replace(good, std::regex("z_column_offset_mm: \\[0, "),
                                               "z_column_offset_mm: [.nan, "));
    expectLoadError("non-finite");

    rec.sensor_to_world.z_column_offset_mm.pop_back();
    EXPECT_THROW(toRangeMap(rec), std::invalid_argument);
    fs::remove_all(dir_);
    EXPECT_THROW(saveRecording(rec, dir_.string()), FileError);
    EXPECT_FALSE(isRecording(dir_.string()));
}

TEST_F(RecordingFiles, InconsistentRecordingIsNotWritten) {
    Recording rec = testing::makeRecording();
    rec.raw.pop_back();
    EXPECT_THROW(saveRecording(rec, dir_.string()), FileError);
    EXPECT_FALSE(isRecording(dir_.string()));
}

TEST(Recording, ChecksumIsFnv1a64OfLittleEndianBytes) {
    EXPECT_EQ(rawChecksum({}), "cbf29ce484222325");   // FNV-1a 64 offset basis
    EXPECT_NE(rawChecksum({1}), rawChecksum({256}));  // byte order matters
}

}  // namespace
}  // namespace pickcell
