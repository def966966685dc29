#include "matching/icp.h"

#include <algorithm>
#include <cmath>

namespace pickcell {
namespace {

// Partner of p' on the grid. On the footprint: the closest cluster cell of the
// 3 x 3 window around the projection, and its normal (projective association,
// no search structure over the scene). Off the footprint: the nearest
// footprint cell, along the line to it.
bool partner(const ClusterView& v, const Eigen::Vector3d& p, Correspondence& c, bool& on_surface) {
    const Eigen::Vector2d uv = v.projection.project(p);
    if (!uv.allFinite()) return false;
    const int col = static_cast<int>(std::lround(uv.x())) - v.col0;
    const int row = static_cast<int>(std::lround(uv.y())) - v.row0;
    const int rc = std::clamp(row, 0, v.rows - 1), cc = std::clamp(col, 0, v.cols - 1);
    const int centre = rc * v.cols + cc;
    if (rc == row && cc == col && v.valid(centre)) {
        double best = std::numeric_limits<double>::infinity();
        int best_i = -1;
        for (int r = std::max(0, rc - 1); r <= std::min(v.rows - 1, rc + 1); ++r) {
            for (int k = std::max(0, cc - 1); k <= std::min(v.cols - 1, cc + 1); ++k) {
                const int i = r * v.cols + k;
                if (!v.valid(i) || std::isnan(v.normals[i].x())) continue;
                const double d = (v.points[i].cast<double>() - p).squaredNorm();
                if (d < best) best = d, best_i = i;
            }
        }
        if (best_i >= 0) {
            c.b = v.points[best_i].cast<double>();
            c.u = v.normals[best_i].cast<double>();
            on_surface = true;
            return true;
        }
    }
    const int j = v.nearest[centre];
    if (j < 0) return false;
    c.b = v.points[j].cast<double>();
    const Eigen::Vector3d d = p - c.b;
    const double n = d.norm();
    if (n < 1e-9) return false;
    c.u = d / n;
    on_surface = false;
    return true;
}

}  // namespace

bool IcpOptions::IsValid(std::string* error) const {
    std::string e;
    if (max_iterations < 1) e = "max_iterations < 1";
    if (!(gate_end_mm > 0.0 && gate_start_mm >= gate_end_mm)) e = "need 0 < gate_end <= gate_start";
    if (!(gate_shrink > 0.0 && gate_shrink <= 1.0)) e = "gate_shrink outside (0, 1]";
    if (solver_iterations < 1) e = "solver_iterations < 1";
    if (min_correspondences < 6) e = "min_correspondences < 6 (a pose has 6 dof)";
    if (error) *error = e;
    return e.empty();
}

int associate(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
              const CentredPose& pose, double gate_mm, double score_scale_mm,
              std::vector<Correspondence>& corr, double* score) {
    const Eigen::Matrix3d R = pose.q.toRotationMatrix();
    const double scale = 0.5 * gate_mm;
    corr.resize(a.size());
    int accepted = 0;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        Correspondence& c = corr[i];
        c.a = a[i];
        c.s = 0.0;
        const Eigen::Vector3d p = R * a[i] + pose.t;
        bool on_surface = false;
        if (!partner(cluster, p, c, on_surface)) continue;
        const double e = c.u.dot(p - c.b);
        if (on_surface) sum += 1.0 / (1.0 + std::pow(e / score_scale_mm, 2));
        if (std::abs(e) > gate_mm) continue;
        c.s = 1.0 / std::sqrt(1.0 + std::pow(e / scale, 2));  // sqrt of the Cauchy weight
        ++accepted;
    }
    if (score) *score = a.empty() ? 0.0 : sum / a.size();
    return accepted;
}

IcpSummary alignIcp(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
                    const CentredPose& initial, const IcpOptions& options) {
    IcpSummary out;
    out.pose = initial;
    if (!options.IsValid(&out.message)) return out;
    if (!cluster.ok) {
        out.message = "cluster view is not usable";
        return out;
    }
    std::vector<Correspondence> corr;
    double x_q[4] = {initial.q.x(), initial.q.y(), initial.q.z(), initial.q.w()};
    double x_t[3] = {initial.t.x(), initial.t.y(), initial.t.z()};
    corr.resize(a.size());
    ceres::Problem problem;
    problem.AddParameterBlock(x_q, 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(x_t, 3);
    problem.AddResidualBlock(new IcpCost(&corr), nullptr, x_q, x_t);

    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.solver_iterations;
    so.num_threads = 1;  // the pairs are the parallel unit
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;

    double gate = options.gate_start_mm;
    out.message = "did not converge within max_iterations";
    for (int k = 0; k < options.max_iterations; ++k) {
        gate =
            std::max(options.gate_end_mm, options.gate_start_mm * std::pow(options.gate_shrink, k));
        const CentredPose before{Eigen::Quaterniond(x_q[3], x_q[0], x_q[1], x_q[2]),
                                 Eigen::Vector3d(x_t[0], x_t[1], x_t[2])};
        if (associate(a, cluster, before, gate, options.gate_end_mm / 2, corr) <
            options.min_correspondences) {
            out.message = "too few correspondences";
            out.iterations = k + 1;
            return out;
        }
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        out.iterations = k + 1;
        if (!summary.IsSolutionUsable()) {
            out.message = "ceres: " + summary.message;
            return out;
        }
        const Eigen::Quaterniond q_after(x_q[3], x_q[0], x_q[1], x_q[2]);
        const double dt = (Eigen::Vector3d(x_t[0], x_t[1], x_t[2]) - before.t).norm();
        const double dr = q_after.angularDistance(before.q);
        if (gate <= options.gate_end_mm && dt < options.translation_tol_mm &&
            dr < options.rotation_tol_rad) {
            out.converged = true;
            out.message = "converged";
            break;
        }
    }
    out.pose.q = Eigen::Quaterniond(x_q[3], x_q[0], x_q[1], x_q[2]).normalized();
    out.pose.t = Eigen::Vector3d(x_t[0], x_t[1], x_t[2]);
    out.gate_mm = gate;
    out.inliers = associate(a, cluster, out.pose, gate, options.gate_end_mm / 2, corr, &out.score);
    double ss = 0.0;
    for (const Correspondence& c : corr) {
        if (c.s > 0.0) ss += std::pow(c.u.dot(out.pose.q * c.a + out.pose.t - c.b), 2);
    }
    out.rms_mm = out.inliers > 0 ? std::sqrt(ss / out.inliers) : out.rms_mm;
    return out;
}

}  // namespace pickcell
