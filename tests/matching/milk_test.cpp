// Real data: PCL's milk carton (Kinect, organised 640 x 480, metres) found
// from no initial guess, against gt_poses.txt (p_scene = T p_model).
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <fstream>
#include <random>
#include <sstream>

#include "core/cloud_io.h"
#include "matching/match.h"

namespace pickcell {
namespace {

const std::string kDir = std::string(PICKCELL_SHARED_DATA) + "/pcl_milk/";

// The 4 x 4 block that follows the line naming `model` in gt_poses.txt.
Eigen::Matrix4d groundTruth(const std::string& model) {
    std::ifstream in(kDir + "gt_poses.txt");
    std::string line;
    while (std::getline(in, line) && line != model) {
    }
    Eigen::Matrix4d T;
    for (int r = 0; r < 4 && std::getline(in, line); ++r) {
        std::istringstream s(line);
        for (int c = 0; c < 4; ++c) s >> T(r, c);
    }
    return T;
}

class MilkTest : public ::testing::Test {
  protected:
    void SetUp() override {
        scene = loadOrganisedPcd(kDir + "milk_cartoon_all_small_clorox.pcd", 1000.0);
        pcl::PointCloud<pcl::PointXYZ> model;
        ASSERT_EQ(pcl::io::loadPCDFile(kDir + "milk_tutorial_objframe.pcd", model), 0);
        milk.part = "milk";
        milk.id = 1;
        for (const pcl::PointXYZ& p : model) {
            if (std::isfinite(p.z)) milk.points.emplace_back(1000 * p.x, 1000 * p.y, 1000 * p.z);
        }
        // Segmentation is another module: the carton's cluster is the scene's
        // points inside the bbox that gt_poses.txt gives (mm, 1 mm margin).
        const Eigen::Vector3f lo(-141, -265, 713), hi(15, -11, 892);
        for (CellIndex i : validCells(scene)) {
            const Eigen::Vector3f p(scene[i].x, scene[i].y, scene[i].z);
            if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) {
                cluster.push_back(i);
            }
        }
        params.coarse_method = "principal_axes";
        params.coarse_candidates = 4;
        params.icp_distance_start_mm = 20.0;  // Kinect scale: PCA frames agree to a few degrees
        params.icp_distance_end_mm = 1.0;
        params.max_error_mm = 5.0;
        params.crop_margin_mm = 10.0;
    }
    RangeMap scene;
    Template milk;
    CellIndices cluster;
    MatchingParams params;
};

TEST_F(MilkTest, CartonFoundWithoutInitialGuess) {
    ASSERT_GT(milk.points.size(), 10000u);
    ASSERT_GT(cluster.size(), milk.points.size() / 2);
    const MatchResult r = matchClusters(scene, {cluster}, {milk}, params);
    ASSERT_TRUE(r.ok) << r.message;
    const ClusterMatch& m = r.clusters[0];
    const TemplateScore& s = m.scores[0];
    std::printf("cluster %zu cells, template %zu points; OF %.1f%% EF %.3f mm, %d rounds, %s\n",
                cluster.size(), milk.points.size(), s.overlap_percent, s.error_mm, s.iterations,
                s.message.c_str());
    ASSERT_TRUE(m.assigned) << m.reason;
    Eigen::Matrix4d truth = groundTruth("milk_tutorial_objframe.pcd");
    truth.block<3, 1>(0, 3) *= 1000.0;
    const Eigen::Matrix4d est = m.pick.T_world_part.matrix();
    const double mm = (est.block<3, 1>(0, 3) - truth.block<3, 1>(0, 3)).norm();
    const double deg = Eigen::AngleAxisd(Eigen::Matrix3d(est.block<3, 3>(0, 0).transpose() *
                                                         truth.block<3, 3>(0, 0)))
                           .angle() *
                       180 / M_PI;
    std::printf("pose error %.4f mm %.4f deg\n", mm, deg);
    EXPECT_LE(mm, 1.0);
    EXPECT_LE(deg, 0.5);
}

// The same carton with the template expressed in arbitrary frames (seeded):
// the coarse stage must not depend on how the model frame was chosen.
TEST_F(MilkTest, FoundForAnyTemplateFrame) {
    Eigen::Matrix4d truth = groundTruth("milk_tutorial_objframe.pcd");
    truth.block<3, 1>(0, 3) *= 1000.0;
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    const std::vector<Eigen::Vector3f> original = milk.points;
    for (int k = 0; k < 3; ++k) {
        Eigen::Isometry3d F = Eigen::Isometry3d::Identity();  // p_new = F p_model
        F.linear() =
            Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
        F.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 100.0;
        for (std::size_t i = 0; i < original.size(); ++i) {
            milk.points[i] = (F * original[i].cast<double>()).cast<float>();
        }
        const MatchResult r = matchClusters(scene, {cluster}, {milk}, params);
        ASSERT_TRUE(r.ok && r.clusters[0].assigned)
            << "frame " << k << ": " << r.clusters[0].reason;
        const Eigen::Matrix4d expected = truth * F.inverse().matrix();
        const Eigen::Matrix4d est = r.clusters[0].pick.T_world_part.matrix();
        EXPECT_LE((est.block<3, 1>(0, 3) - expected.block<3, 1>(0, 3)).norm(), 1.0)
            << "frame " << k;
        const Eigen::AngleAxisd d(
            Eigen::Matrix3d(est.block<3, 3>(0, 0).transpose() * expected.block<3, 3>(0, 0)));
        EXPECT_LE(d.angle() * 180 / M_PI, 0.5) << "frame " << k;
    }
}

}  // namespace
}  // namespace pickcell
