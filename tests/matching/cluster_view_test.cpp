// Cluster view normals (matching/cluster_view.cpp) against a direct plane fit
// per cell: the moving sums must give the normal of the least-squares plane
// through each cell's clipped (2s+1)^2 neighbourhood (least squares in z on a
// height map, total least squares on a camera cloud), NaN where that spans no
// plane.
#include "matching/cluster_view.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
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
    if (!v.projection.pinhole) {
        // z = a x + b y + c by least squares; a line in x, y spans no plane;
        // cells leaving the plane by more than 0.1 mm rms straddle a step,
        // which takes the total least-squares plane below.
        Eigen::MatrixXd A(pts.size(), 3);
        Eigen::VectorXd z(pts.size());
        for (std::size_t k = 0; k < pts.size(); ++k) {
            A.row(k) << pts[k].x(), pts[k].y(), 1.0;
            z(k) = pts[k].z();
        }
        const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
        if (qr.rank() < 3) return none;
        const Eigen::Vector3d abc = qr.solve(z);
        const double rms = std::sqrt((A * abc - z).squaredNorm() / pts.size());
        if (rms <= 0.1) return Eigen::Vector3d(-abc(0), -abc(1), 1.0).normalized().cast<float>();
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / static_cast<double>(pts.size()));
    if (eig.eigenvalues()(1) <= 1e-8 * eig.eigenvalues()(2)) return none;
    return eig.eigenvectors().col(0).cast<float>();
}

// Every cell's normal against directNormal, for spans 1 to 3.
void expectDirectNormals(const RangeMap& map, const CellIndices& cells, bool pinhole) {
    MatchingParams params;
    for (int span : {1, 2, 3}) {
        params.normal_span_cells = span;
        const ClusterView v = makeClusterView(map, cells, params);
        ASSERT_TRUE(v.ok);
        ASSERT_EQ(v.projection.pinhole, pinhole);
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

// A tilted, curved, noisy patch with random dropouts and a 3 mm step across
// it, beside a strip one cell wide (a line: no plane) and two lone cells;
// `at(r, c, z)` places a cell.
CellIndices patchStripAndLoneCells(RangeMap& map,
                                   const std::function<Point3f(int, int, float)>& at) {
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    CellIndices cells;
    auto put = [&](int r, int c, float z) {
        map.at(r, c) = at(r, c, z);
        cells.push_back(map.index(r, c));
    };
    for (int r = 5; r < 45; ++r) {
        for (int c = 5; c < 60; ++c) {
            if (u(rng) < 0.1f) continue;
            const float x = 0.15f * c, y = 0.2f * r;
            const float step = c < 35 ? 0.0f : 3.0f;
            put(r, c, 10.0f + step + 0.3f * x - 0.2f * y + 0.05f * x * y + noise(rng));
        }
    }
    for (int c = 65; c < 78; ++c) put(50, c, 4.0f);
    put(55, 10, 3.0f);
    put(55, 40, 3.0f);
    return cells;
}

TEST(ClusterViewNormals, EqualDirectPlaneFitsOnAHeightMap) {
    RangeMap map(60, 80);
    map.grid = {0.0, 0.15, 0.0, 0.2};
    const CellIndices cells = patchStripAndLoneCells(
        map, [](int r, int c, float z) { return Point3f{0.15f * c, 0.2f * r, z}; });
    expectDirectNormals(map, cells, false);
}

TEST(ClusterViewNormals, EqualDirectPlaneFitsOnACameraCloud) {
    // The same surface seen by a pinhole camera 200 mm away (f = 1000 px):
    // x / z and y / z follow the grid.
    RangeMap map(60, 80);
    const CellIndices cells = patchStripAndLoneCells(map, [](int r, int c, float h) {
        const float z = 200.0f - h;
        return Point3f{(c - 40) * z / 1000.0f, (r - 30) * z / 1000.0f, z};
    });
    expectDirectNormals(map, cells, true);
}

}  // namespace
}  // namespace pickcell
