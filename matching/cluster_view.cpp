#include "matching/cluster_view.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace pickcell {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Least-squares line value = a * u + b from running sums: no copy of the
// cells into vectors, whose growth and page faults showed in a view's
// profile.
struct LineFit {
    double n = 0, su = 0, sv = 0, suu = 0, suv = 0;
    void add(double u, double value) {
        n += 1, su += u, sv += value, suu += u * u, suv += u * value;
    }
    bool solve(double& a, double& b) const {
        const double det = n * suu - su * su;
        if (!(std::abs(det) > 1e-12 * n * n)) return false;
        a = (n * suv - su * sv) / det;
        b = (sv - a * su) / n;
        return true;
    }
};

// Both models fitted on the cluster's own cells; the better one wins.
GridProjection fitProjection(const RangeMap& scene, const CellIndices& cells) {
    GridProjection best;
    best.rms_cells = std::numeric_limits<double>::infinity();
    for (bool pinhole : {false, true}) {
        auto uv = [&](const Point3f& p) {
            return pinhole ? Eigen::Vector2d(p.x / p.z, p.y / p.z) : Eigen::Vector2d(p.x, p.y);
        };
        LineFit fx, fy;
        bool usable = true;
        for (CellIndex i : cells) {
            const Point3f& p = scene[i];
            if (!p.valid()) continue;
            if (pinhole && !(p.z > 0.0f)) usable = false;
            const Eigen::Vector2d q = uv(p);
            fx.add(q.x(), scene.colOf(i));
            fy.add(q.y(), scene.rowOf(i));
        }
        GridProjection g;
        g.pinhole = pinhole;
        if (!usable || !fx.solve(g.ax, g.bx) || !fy.solve(g.ay, g.by)) continue;
        double ss = 0.0;  // squared residuals in cells, both axes
        for (CellIndex i : cells) {
            const Point3f& p = scene[i];
            if (!p.valid()) continue;
            const Eigen::Vector2d q = uv(p);
            ss += std::pow(g.ax * q.x() + g.bx - scene.colOf(i), 2) +
                  std::pow(g.ay * q.y() + g.by - scene.rowOf(i), 2);
        }
        g.rms_cells = std::sqrt(ss / fx.n);
        if (g.rms_cells < best.rms_cells) best = g;
    }
    return best;
}

// A neighbourhood whose cells leave the plane fitted in z by more than this
// (rms, mm; 5 sigma of the sensor's noise) straddles a step: no surface.
constexpr double kMaxPlaneRmsMm = 0.1;

// Normal of the plane z = a x + b y + c fitted to a neighbourhood with the
// centred second moments `cov` by least squares in z: on a height map x and y
// are the grid's and exact, the noise is in z alone, so this is the fit the
// noise model asks for (total least squares also minimises distances in x and
// y). Solving the 2 x 2 normal equations
//     [sxx sxy] [a]   [sxz]
//     [sxy syy] [b] = [syz]
// replaces a 3 x 3 eigen decomposition (its trigonometry was most of the
// normals' time). Normal (-a, -b, 1) / |.|, NaN if the cells lie on one line
// in the plane (a vanishing determinant of the xy moments). off_plane if they
// leave the plane by more than kMaxPlaneRmsMm: across a step neither fit is a
// surface, and the caller takes the total least-squares plane, which leans
// toward the step's unseen wall, the pull the ICP's step handling was built
// on (a step block's two pieces align only with it: Fragments tests).
Eigen::Vector3f heightMapNormal(const Eigen::Matrix3d& cov, bool& off_plane) {
    off_plane = false;
    const double sxx = cov(0, 0), sxy = cov(0, 1), syy = cov(1, 1);
    const double det = sxx * syy - sxy * sxy;
    if (!(det > 1e-8 * (sxx + syy) * (sxx + syy))) return Eigen::Vector3f::Constant(kNaN);
    const double a = (cov(0, 2) * syy - cov(1, 2) * sxy) / det;
    const double b = (cov(1, 2) * sxx - cov(0, 2) * sxy) / det;
    // Mean squared residual in z: szz - (a sxz + b syz).
    off_plane = cov(2, 2) - a * cov(0, 2) - b * cov(1, 2) > kMaxPlaneRmsMm * kMaxPlaneRmsMm;
    if (off_plane) return Eigen::Vector3f::Constant(kNaN);
    return Eigen::Vector3d(-a, -b, 1.0).normalized().cast<float>();
}

// Normal of the least-squares plane through the valid cells of each valid
// cell's (2s+1)^2 neighbourhood (clipped at the window): on a height map the
// fit in z (heightMapNormal) unless the cells straddle a step; there, and on a
// camera cloud, whose noise runs along the rays, the eigenvector of the
// smallest eigenvalue of their covariance. A wider window than two differences
// averages the z quantisation (0.06 mm over 0.1 mm cells would tilt a two-cell
// difference by up to 30°).
//
// The covariance needs only the neighbourhood's count, sums and sums of
// products (10 moments). One sum per window column slides down the rows (add
// the row entering, subtract the row leaving) and each cell adds its 2s+1
// column sums, so a cell costs O(s) instead of O(s^2) point reads and
// products; summing them directly was ~2/3 of a cluster view's time. The
// moments are of coordinates relative to the cluster's centroid, so the
// sliding subtraction loses ~1e-9 mm^2 where a flat patch's smallest moment
// is ~1e-2: the normals agree with direct fits to ~1e-7 (test).
void planeNormals(ClusterView& v, int s) {
    const bool height_map = !v.projection.pinhole;
    constexpr int kMoments = 10;  // n, x, y, z, xx, xy, xz, yy, yz, zz
    using Moments = std::array<double, kMoments>;
    std::vector<Moments> column(v.cols, Moments{});
    auto accumulate = [&](Moments& m, int i, double sign) {
        if (!v.valid(i)) return;
        const Eigen::Vector3d p = v.points[i].cast<double>() - v.centroid;
        const double x = p.x(), y = p.y(), z = p.z();
        const double terms[kMoments] = {1, x, y, z, x * x, x * y, x * z, y * y, y * z, z * z};
        for (int k = 0; k < kMoments; ++k) m[k] += sign * terms[k];
    };
    for (int r = 0; r < std::min(s, v.rows); ++r) {
        for (int c = 0; c < v.cols; ++c) accumulate(column[c], r * v.cols + c, 1.0);
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    for (int r = 0; r < v.rows; ++r) {
        for (int c = 0; c < v.cols; ++c) {
            if (r + s < v.rows) accumulate(column[c], (r + s) * v.cols + c, 1.0);
            if (r - s - 1 >= 0) accumulate(column[c], (r - s - 1) * v.cols + c, -1.0);
        }
        for (int c = 0; c < v.cols; ++c) {
            const int i = r * v.cols + c;
            if (!v.valid(i)) continue;
            Moments m{};
            for (int cc = std::max(0, c - s); cc <= std::min(v.cols - 1, c + s); ++cc) {
                for (int k = 0; k < kMoments; ++k) m[k] += column[cc][k];
            }
            const double n = m[0];
            if (n < 4) continue;  // NaN stays
            const Eigen::Vector3d mean(m[1] / n, m[2] / n, m[3] / n);
            Eigen::Matrix3d cov;
            cov << m[4], m[5], m[6], m[5], m[7], m[8], m[6], m[8], m[9];
            cov = cov / n - mean * mean.transpose();
            if (height_map) {
                bool off_plane = false;
                const Eigen::Vector3f normal = heightMapNormal(cov, off_plane);
                if (!off_plane) {
                    v.normals[i] = normal;  // NaN on a line
                    continue;
                }
            }
            eig.computeDirect(cov);
            // Cells on one line span no plane: the middle eigenvalue is then
            // zero up to the rounding of the moments.
            if (eig.eigenvalues()(1) <= 1e-8 * eig.eigenvalues()(2)) continue;
            v.normals[i] = eig.eigenvectors().col(0).cast<float>();
        }
    }
}

}  // namespace

ClusterView makeClusterView(const RangeMap& scene, const CellIndices& cells,
                            const MatchingParams& params) {
    ClusterView v;
    v.scene = &scene;
    v.join_tolerance_mm = params.join_tolerance_mm;
    v.hidden_step_mm = params.hidden_step_mm;
    const CellBox box = boundingBox(scene, cells);
    if (cells.size() < 16 || box.empty()) return v;
    v.projection = fitProjection(scene, cells);
    if (!std::isfinite(v.projection.rms_cells)) return v;

    // Cell size in mm at the cluster: 1 / slope (times depth for a pinhole).
    std::size_t n = 0;
    double top = -std::numeric_limits<double>::infinity();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
    for (CellIndex i : cells) {
        const Point3f& p = scene[i];
        if (!p.valid()) continue;
        const Eigen::Vector3d q(p.x, p.y, p.z);
        sum += q;
        sq += q * q.transpose();
        top = std::max(top, q.z());
        ++n;
    }
    if (n < 16) return v;
    v.count = n;
    v.centroid = sum / n;
    v.covariance = sq / n - v.centroid * v.centroid.transpose();
    v.top_z = top;
    const double depth = v.projection.pinhole ? v.centroid.z() : 1.0;
    v.projection.dx_mm = depth / std::abs(v.projection.ax);
    v.projection.dy_mm = depth / std::abs(v.projection.ay);
    v.projection.cell_mm = 0.5 * (v.projection.dx_mm + v.projection.dy_mm);
    if (!v.projection.pinhole) v.footprint_mm2 = n * v.projection.dx_mm * v.projection.dy_mm;
    if (!v.projection.pinhole && params.shadow_camera_angle_deg > 0.0) {
        v.shadows.modelled = true;
        v.shadows.camera_rise = 1.0 / std::tan(params.shadow_camera_angle_deg * M_PI / 180.0);
        v.shadows.camera_side = params.shadow_camera_side == "-y" ? -1 : 1;
        v.shadows.laser_x_mm = params.shadow_laser_x_mm;
        v.shadows.laser_z_mm = params.shadow_laser_height_mm;
    }

    const int margin = static_cast<int>(std::ceil(params.crop_margin_mm / v.projection.cell_mm));
    v.row0 = std::max(0, box.row_min - margin);
    v.col0 = std::max(0, box.col_min - margin);
    v.rows = std::min(scene.rows() - 1, box.row_max + margin) - v.row0 + 1;
    v.cols = std::min(scene.cols() - 1, box.col_max + margin) - v.col0 + 1;
    v.points.assign(static_cast<std::size_t>(v.rows) * v.cols, Eigen::Vector3f::Constant(kNaN));
    CellBox& b = v.cells_box;
    b.row_min = b.col_min = std::numeric_limits<int>::max();
    b.row_max = b.col_max = std::numeric_limits<int>::min();
    for (CellIndex i : cells) {
        const Point3f& p = scene[i];
        if (!p.valid()) continue;
        const int r = scene.rowOf(i), c = scene.colOf(i);
        v.points[v.windowIndex(r, c)] = {p.x, p.y, p.z};
        b.row_min = std::min(b.row_min, r), b.row_max = std::max(b.row_max, r);
        b.col_min = std::min(b.col_min, c), b.col_max = std::max(b.col_max, c);
    }

    v.normals.assign(v.points.size(), Eigen::Vector3f::Constant(kNaN));
    planeNormals(v, params.normal_span_cells);

    // Nearest cluster cell of every window cell (exact Euclidean distance
    // transform with per-pixel labels): the partner of a template point that
    // falls outside the cluster's footprint.
    cv::Mat outside(v.rows, v.cols, CV_8UC1);
    for (int i = 0; i < v.rows * v.cols; ++i) outside.data[i] = v.valid(i) ? 0 : 1;
    cv::Mat dist, labels;
    cv::distanceTransform(outside, dist, labels, cv::DIST_L2, cv::DIST_MASK_5,
                          cv::DIST_LABEL_PIXEL);
    std::vector<int32_t> cell_of_label(v.rows * v.cols + 1, -1);
    const int32_t* lab = labels.ptr<int32_t>();
    for (int i = 0; i < v.rows * v.cols; ++i) {
        if (v.valid(i)) cell_of_label[lab[i]] = i;
    }
    v.nearest.resize(v.points.size());
    for (int i = 0; i < v.rows * v.cols; ++i) v.nearest[i] = cell_of_label[lab[i]];

    // Signed outline distance: each side's distance to the nearest cell of the
    // other, less half a cell (the outline runs along the cells' borders).
    cv::Mat inside = 1 - outside, dist_in;
    cv::distanceTransform(inside, dist_in, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    v.outline_distance.resize(v.points.size());
    const float* d_out = dist.ptr<float>();  // outside cells: distance to the cluster
    const float* d_in = dist_in.ptr<float>();
    for (int i = 0; i < v.rows * v.cols; ++i) {
        v.outline_distance[i] = v.valid(i) ? 0.5f - d_in[i] : d_out[i] - 0.5f;
    }
    v.ok = true;
    return v;
}

}  // namespace pickcell
