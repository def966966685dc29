// Pose conventions: roll/pitch/yaw, canonical poses of symmetric parts,
// symmetry text.
#include "matching/pose.h"

#include <gtest/gtest.h>

namespace pickcell {
namespace {

TEST(PoseTest, RollPitchYawRoundTrip) {
    for (double roll : {-2.5, -0.3, 0.0, 1.1}) {
        for (double pitch : {-1.2, 0.0, 0.4}) {
            for (double yaw : {-3.0, 0.2, 2.9}) {
                const Eigen::Vector3d rpy = rollPitchYaw(fromRollPitchYaw(roll, pitch, yaw));
                EXPECT_NEAR(rpy.x(), roll, 1e-12);
                EXPECT_NEAR(rpy.y(), pitch, 1e-12);
                EXPECT_NEAR(rpy.z(), yaw, 1e-12);
            }
        }
    }
    // The convention: yaw alone is a rotation about world z.
    EXPECT_TRUE(fromRollPitchYaw(0, 0, 0.5).isApprox(
        Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix()));
}

Eigen::Isometry3d yawAt(double yaw, const Eigen::Vector3d& t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = fromRollPitchYaw(0, 0, yaw);
    T.translation() = t;
    return T;
}

TEST(PoseTest, CyclicSymmetryPicksTheSmallestEquivalentRotation) {
    const Symmetry c4 = *parseSymmetry("c4:z", Eigen::Vector3d(5, 0, 0));
    const Eigen::Isometry3d T = yawAt(100.0 * M_PI / 180, {10, 20, 0});
    const Eigen::Isometry3d C = canonicalPose(T, c4);
    EXPECT_NEAR(rollPitchYaw(C.linear()).z(), 10.0 * M_PI / 180, 1e-12);
    // The axis point maps to the same place: the part did not move.
    EXPECT_TRUE((C * c4.point).isApprox(T * c4.point));
    // Every equivalent pose has the same canonical pose.
    for (int k = 0; k < 4; ++k) {
        const Eigen::Isometry3d E = T * Eigen::Translation3d(c4.point) *
                                    Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()) *
                                    Eigen::Translation3d(-c4.point);
        EXPECT_TRUE(canonicalPose(E, c4).isApprox(C, 1e-12)) << k;
    }
}

TEST(PoseTest, ContinuousSymmetryRemovesTheRotationAboutTheAxis) {
    const Symmetry s = *parseSymmetry("continuous:z");
    const Eigen::Isometry3d T = yawAt(2.0, {1, 2, 3});
    const Eigen::Isometry3d C = canonicalPose(T, s);
    EXPECT_TRUE(C.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_TRUE(C.translation().isApprox(T.translation()));
    // A tilted axis keeps its tilt.
    Eigen::Isometry3d tilted = T;
    tilted.linear() = fromRollPitchYaw(0.2, 0.0, 0.0) * T.linear();
    const Eigen::Isometry3d Ct = canonicalPose(tilted, s);
    EXPECT_TRUE((Ct.linear() * Eigen::Vector3d::UnitZ())
                    .isApprox(tilted.linear() * Eigen::Vector3d::UnitZ()));
    EXPECT_LT(Eigen::AngleAxisd(Ct.linear()).angle(), 0.2 + 1e-9);
}

TEST(PoseTest, NoSymmetryKeepsThePose) {
    const Eigen::Isometry3d T = yawAt(2.0, {1, 2, 3});
    EXPECT_TRUE(canonicalPose(T, Symmetry{}).isApprox(T));
}

TEST(PoseTest, SymmetryText) {
    EXPECT_EQ(parseSymmetry("none")->kind, Symmetry::Kind::kNone);
    const Symmetry c6 = *parseSymmetry("c6:x");
    EXPECT_EQ(c6.kind, Symmetry::Kind::kCyclic);
    EXPECT_EQ(c6.order, 6);
    EXPECT_TRUE(c6.axis.isApprox(Eigen::Vector3d::UnitX()));
    EXPECT_EQ(toString(c6), "c6:x");
    EXPECT_EQ(toString(*parseSymmetry("continuous:y")), "continuous:y");
    for (const char* bad : {"c1:z", "c:z", "c2", "c2:w", "cx:z", "spherical:z", ""}) {
        EXPECT_FALSE(parseSymmetry(bad).has_value()) << bad;
    }
}

}  // namespace
}  // namespace pickcell
