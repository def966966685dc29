// T_robot_world from point pairs: a known transform is recovered through
// noise, degenerate pair sets and a badly touched mark are refused.
#include "calibration/robot_calibration.h"

#include <gtest/gtest.h>

#include <random>

namespace pickcell {
namespace {

constexpr double kNoiseMm = 0.05;  // TCP touching + mark measuring, per axis

Eigen::Isometry3d someTransform(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    T.translation() = Eigen::Vector3d(600 * u(rng), 600 * u(rng), 300 * u(rng));
    return T;
}

// Marks spread over a 200 x 150 mm plate and a 60 mm calibration block.
std::vector<PointPair> pairsOf(const Eigen::Isometry3d& T_robot_world, int n, std::mt19937& rng,
                               double noise_mm = kNoiseMm) {
    std::uniform_real_distribution<double> x(0.0, 200.0), y(0.0, 150.0), z(0.0, 60.0);
    std::normal_distribution<double> noise(0.0, noise_mm);
    std::vector<PointPair> pairs;
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d w(x(rng), y(rng), z(rng));
        const Eigen::Vector3d e(noise(rng), noise(rng), noise(rng));
        pairs.push_back({w, T_robot_world * w + e});
    }
    return pairs;
}

double angleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

class RobotCalibrationTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(RobotCalibrationTest, RecoversAKnownTransformThroughNoise) {
    std::mt19937 rng(GetParam());
    const Eigen::Isometry3d T = someTransform(rng);
    for (int n : {4, 8, 20}) {
        const std::vector<PointPair> pairs = pairsOf(T, n, rng);
        const RobotCalibrationResult r = fitRobotCalibration(pairs, {});
        ASSERT_TRUE(r.ok) << n << ": " << r.message;
        // 0.05 mm noise per axis over marks ~60 mm apart in z: about 0.05 deg per axis;
        // four random marks can be badly placed, so 0.2 deg for them, 0.1 deg from eight.
        EXPECT_LT(angleDeg(r.T_robot_world.rotation(), T.rotation()), n < 8 ? 0.2 : 0.1) << n;
        EXPECT_LT((r.T_robot_world.translation() - T.translation()).norm(), 0.3) << n;
        ASSERT_EQ(r.residuals_mm.size(), static_cast<std::size_t>(n));
        EXPECT_LT(r.rms_mm, 4 * kNoiseMm) << n;
        EXPECT_GE(r.max_mm, r.rms_mm);
        // The residuals are those of the returned transform.
        for (int i = 0; i < n; ++i) {
            const PointPair& p = pairs[static_cast<std::size_t>(i)];
            EXPECT_NEAR(r.residuals_mm[static_cast<std::size_t>(i)],
                        (r.T_robot_world * p.p_world - p.p_robot).norm(), 1e-9);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RobotCalibrationTest, ::testing::Values(1u, 2u, 3u, 4u));

TEST(RobotCalibration, RobustLossLowersTheWeightOfOneBadTouch) {
    std::mt19937 rng(5);
    const Eigen::Isometry3d T = someTransform(rng);
    std::vector<PointPair> pairs = pairsOf(T, 10, rng);
    pairs[3].p_robot += Eigen::Vector3d(0.0, 0.0, 1.5);  // the TCP stopped short of the mark
    RobotCalibrationParams plain;
    RobotCalibrationParams robust;
    robust.huber_mm = 0.1;
    const RobotCalibrationResult a = fitRobotCalibration(pairs, plain);
    const RobotCalibrationResult b = fitRobotCalibration(pairs, robust);
    ASSERT_TRUE(a.ok) << a.message;
    ASSERT_TRUE(b.ok) << b.message;
    EXPECT_EQ(b.worst_pair, 3);
    EXPECT_LT((b.T_robot_world.translation() - T.translation()).norm(),
              (a.T_robot_world.translation() - T.translation()).norm());
}

TEST(RobotCalibration, RefusesDegeneratePairSets) {
    std::mt19937 rng(7);
    const Eigen::Isometry3d T = someTransform(rng);
    const RobotCalibrationParams params;

    const RobotCalibrationResult few = fitRobotCalibration(pairsOf(T, 3, rng), params);
    EXPECT_FALSE(few.ok);
    EXPECT_NE(few.message.find("at least 4 point pairs, got 3"), std::string::npos) << few.message;

    std::vector<PointPair> twice = pairsOf(T, 5, rng);
    twice[4] = twice[1];
    const RobotCalibrationResult same = fitRobotCalibration(twice, params);
    EXPECT_FALSE(same.ok);
    EXPECT_NE(same.message.find("pairs 2 and 5 have coincident world points"), std::string::npos)
        << same.message;

    // Marks along one edge of the plate (0.05 mm off the line): rotation about it is free.
    std::normal_distribution<double> noise(0.0, kNoiseMm);
    std::vector<PointPair> line;
    for (int i = 0; i < 6; ++i) {
        const Eigen::Vector3d w(30.0 * i, 10.0 + noise(rng), noise(rng));
        line.push_back({w, T * w});
    }
    const RobotCalibrationResult col = fitRobotCalibration(line, params);
    EXPECT_FALSE(col.ok);
    EXPECT_NE(col.message.find("collinear"), std::string::npos) << col.message;

    // One robot point of another mark: the fit is refused and names the pair.
    std::vector<PointPair> swapped = pairsOf(T, 6, rng);
    std::swap(swapped[2].p_robot, swapped[5].p_robot);
    const RobotCalibrationResult bad = fitRobotCalibration(swapped, params);
    EXPECT_FALSE(bad.ok);
    EXPECT_NE(bad.message.find("exceeds max_residual_mm"), std::string::npos) << bad.message;
    EXPECT_TRUE(bad.worst_pair == 2 || bad.worst_pair == 5) << bad.message;
    EXPECT_EQ(bad.residuals_mm.size(), 6u);
}

}  // namespace
}  // namespace pickcell
