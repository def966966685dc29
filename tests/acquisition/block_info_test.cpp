// The block-info slot format and the stage model: pure functions, no camera.
#include "acquisition/block_info.h"

#include <gtest/gtest.h>

#include <random>

#include "calibration/sensor_to_world.h"
#include "calibration/stage_model.h"

namespace pickcell {
namespace {

TEST(BlockInfo, RoundTripsEncoderExactlyAndTimeToAMicrosecond) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> step(-3, 40);
    BlockInfo in;
    in.frame_id = 65535;
    in.scan_id = 12;
    in.block_index = 3;
    in.blocks_in_scan = 4;
    in.first_profile = 768;
    in.profiles = 232;
    in.scan_profiles = 1000;
    int64_t enc = int64_t{5} << 33;  // beyond 32 bits: only the deltas travel in 32
    double t = 123456.789012;
    for (uint32_t k = 0; k < in.profiles; ++k) {
        in.encoder.push_back(enc += step(rng));
        in.timestamp_s.push_back(t += 50e-6);
    }
    const std::vector<uint8_t> bytes = encodeBlockInfo(in);
    ASSERT_EQ(bytes.size(), block_info::slotBytes(in.profiles));
    BlockInfo out;
    std::string error;
    ASSERT_TRUE(decodeBlockInfo(bytes.data(), bytes.size(), &out, &error)) << error;
    EXPECT_EQ(out.frame_id, in.frame_id);
    EXPECT_EQ(out.scan_id, in.scan_id);
    EXPECT_EQ(out.block_index, in.block_index);
    EXPECT_EQ(out.first_profile, in.first_profile);
    EXPECT_EQ(out.scan_profiles, in.scan_profiles);
    EXPECT_FALSE(out.source_exhausted);
    EXPECT_EQ(out.encoder, in.encoder);
    for (uint32_t k = 0; k < in.profiles; ++k)
        EXPECT_NEAR(out.timestamp_s[k], in.timestamp_s[k], 1e-6);
}

TEST(BlockInfo, RejectsGarbageAndShortSlots) {
    std::vector<uint8_t> zeros(block_info::kHeaderBytes, 0);
    BlockInfo out;
    std::string error;
    EXPECT_FALSE(decodeBlockInfo(zeros.data(), zeros.size(), &out, &error));
    BlockInfo idle;
    idle.source_exhausted = true;
    std::vector<uint8_t> bytes = encodeBlockInfo(idle);
    ASSERT_TRUE(decodeBlockInfo(bytes.data(), bytes.size(), &out, &error));
    EXPECT_TRUE(out.idle());
    EXPECT_TRUE(out.source_exhausted);
    BlockInfo one;
    one.scan_id = 1;
    one.profiles = 1;
    one.encoder = {1};
    one.timestamp_s = {0.0};
    bytes = encodeBlockInfo(one);
    EXPECT_FALSE(decodeBlockInfo(bytes.data(), bytes.size() - 1, &out, &error));
}

TEST(StageModel, EncoderGivesExactYAndConstantSpeedUsesTime) {
    std::vector<RowInfo> rows(3);
    rows[0] = {0.0, 10.0, 100};
    rows[1] = {0.0, 10.001, 103};
    rows[2] = {0.0, 10.002, 110};
    StageModel m;
    m.encoder_resolution_mm = 0.01;
    m.y_origin_mm = 5.0;
    ASSERT_TRUE(m.isValid());
    applyStageModel(m, rows);
    EXPECT_DOUBLE_EQ(rows[1].y_mm, 5.0 + 1.03);
    EXPECT_DOUBLE_EQ(rows[2].y_mm, 5.0 + 1.10);
    EXPECT_NEAR(meanYSpacing(rows), 0.05, 1e-12);
    m.source = StageModel::Source::kConstantSpeed;
    m.speed_mm_s = 200.0;
    applyStageModel(m, rows);
    EXPECT_NEAR(rows[2].y_mm, 5.0 + 200.0 * 0.002, 1e-12);
    m.source = StageModel::Source::kEncoder;
    m.encoder_resolution_mm = 0.0;
    std::string error;
    EXPECT_FALSE(m.isValid(&error));
    EXPECT_NE(error.find("encoder resolution"), std::string::npos);
}

TEST(SensorToWorld, MovesTheXOffsetToTheRoi) {
    const SensorToWorld s = sensorToWorld({0.1, -32.0}, {0.0625, 5.0}, 100);
    EXPECT_DOUBLE_EQ(s.x.apply(0), -32.0 + 10.0);
    EXPECT_DOUBLE_EQ(s.x.apply(3), -32.0 + 10.3);
    EXPECT_DOUBLE_EQ(s.z.apply(16), 6.0);
}

}  // namespace
}  // namespace pickcell
