// Cluster view normals (matching/cluster_view.cpp) against a direct plane fit
// per cell: the moving sums must give the normal of the least-squares plane
// through each cell's clipped (2s+1)^2 neighbourhood, NaN where that spans no
// plane.
#include "matching/cluster_view.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace pickcell {
namespace {

// Normal of the plane through the valid cells of the neighbourhood, summed
// directly (the definition), NaN if fewer than 4 cells or all on one line.
Eigen::Vector3f directNormal(const ClusterView& v, int r, int c, int s) {
    std::vector<Eigen::Vector3d> pts;
    for (int rr = std::max(0, r - s); rr <= std::min(v.rows - 1, r + s); ++rr) {
        for (int cc = std::max(0, c - s); cc <= std::min(v.cols - 1, c + s); ++cc) {
            if (v.valid(rr * v.cols + cc)) pts.push_back(v.points[rr * v.cols + cc].cast<double>());
        }
    }
    const Eigen::Vector3f none = Eigen::Vector3f::Constant(std::nanf(""));
    if (pts.size() < 4) return none;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / static_cast<double>(pts.size()));
    if (eig.eigenvalues()(1) <= 1e-8 * eig.eigenvalues()(2)) return none;
    return eig.eigenvectors().col(0).cast<float>();
}

TEST(ClusterViewNormals, EqualDirectPlaneFitsOnANoisySurfaceWithHolesAndALine) {
    // A tilted, curved, noisy patch with random dropouts, beside a strip one
    // cell wide (a line: no plane) and two lone cells.
    RangeMap map(60, 80);
    map.grid = {0.0, 0.15, 0.0, 0.2};
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    CellIndices cells;
    auto put = [&](int r, int c, float z) {
        map.at(r, c) = {0.15f * c, 0.2f * r, z};
        cells.push_back(map.index(r, c));
    };
    for (int r = 5; r < 45; ++r) {
        for (int c = 5; c < 60; ++c) {
            if (u(rng) < 0.1f) continue;
            const float x = 0.15f * c, y = 0.2f * r;
            put(r, c, 10.0f + 0.3f * x - 0.2f * y + 0.05f * x * y + noise(rng));
        }
    }
    for (int c = 65; c < 78; ++c) put(50, c, 4.0f);
    put(55, 10, 3.0f);
    put(55, 40, 3.0f);
    MatchingParams params;
    for (int span : {1, 2, 3}) {
        params.normal_span_cells = span;
        const ClusterView v = makeClusterView(map, cells, params);
        ASSERT_TRUE(v.ok);
        int planes = 0, lines = 0;
        for (int r = 0; r < v.rows; ++r) {
            for (int c = 0; c < v.cols; ++c) {
                const int i = r * v.cols + c;
                if (!v.valid(i)) {
                    EXPECT_TRUE(std::isnan(v.normals[i].x()));
                    continue;
                }
                const Eigen::Vector3f want = directNormal(v, r, c, span);
                if (std::isnan(want.x())) {
                    EXPECT_TRUE(std::isnan(v.normals[i].x())) << "cell " << r << ", " << c;
                    ++lines;
                    continue;
                }
                ASSERT_FALSE(std::isnan(v.normals[i].x())) << "cell " << r << ", " << c;
                // Unit normals, equal up to sign (a plane's normal has two).
                EXPECT_NEAR(std::abs(v.normals[i].dot(want)), 1.0f, 1e-6f)
                    << "cell " << r << ", " << c << " span " << span;
                ++planes;
            }
        }
        EXPECT_GT(planes, 1500);
        EXPECT_GE(lines, 15);  // the strip and the lone cells
    }
}

}  // namespace
}  // namespace pickcell
