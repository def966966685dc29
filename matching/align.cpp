#include "matching/align.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "matching/pose.h"

namespace pickcell {
namespace {

constexpr uint32_t kSubsetSeed = 0x9e3779b9u;

// Fraction of points landing on the cluster, weighted by their height
// agreement 1 / (1 + (dz / sigma)^2): footprint overlap and relief in one
// cheap number (one projection per point, no search).
double quickScore(const std::vector<Eigen::Vector3d>& a, const ClusterView& v,
                  const CentredPose& pose, double sigma) {
    const Eigen::Matrix3d R = pose.q.toRotationMatrix();
    double sum = 0.0;
    for (const Eigen::Vector3d& x : a) {
        const Eigen::Vector3d p = R * x + pose.t;
        int row, col;
        if (!v.projection.cell(p, &row, &col)) continue;
        const int w = v.windowIndex(row, col);
        if (w < 0 || !v.valid(w)) continue;
        sum += 1.0 / (1.0 + std::pow((p.z() - v.points[w].z()) / sigma, 2));
    }
    return a.empty() ? 0.0 : sum / a.size();
}

// Angle of the major principal axis of the xy covariance, and its anisotropy
// (major / minor eigenvalue).
std::pair<double, double> majorAxisXY(const Eigen::Matrix3d& cov) {
    const Eigen::Matrix2d c = cov.topLeftCorner<2, 2>();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c);
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    return {std::atan2(major.y(), major.x()),
            eig.eigenvalues()(1) / std::max(eig.eigenvalues()(0), 1e-12)};
}

// Valid cells of an organised template with a missing 4-neighbour, shuffled.
std::vector<uint32_t> boundaryCells(const RangeMap& map, std::mt19937& rng) {
    std::vector<uint32_t> out;
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            if (!map.at(r, c).valid()) continue;
            const bool edge = r == 0 || c == 0 || r + 1 == map.rows() || c + 1 == map.cols() ||
                              !map.at(r - 1, c).valid() || !map.at(r + 1, c).valid() ||
                              !map.at(r, c - 1).valid() || !map.at(r, c + 1).valid();
            if (edge) out.push_back(static_cast<uint32_t>(map.index(r, c)));
        }
    }
    std::shuffle(out.begin(), out.end(), rng);
    return out;
}

struct Hypothesis {
    double score;
    CentredPose pose;
};

}  // namespace

Eigen::Isometry3d toWorldPart(const CentredPose& pose, const Eigen::Vector3d& centroid) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = pose.q.toRotationMatrix();
    T.translation() = pose.t - T.linear() * centroid;
    return T;
}

PreparedTemplate prepareTemplate(const Template& t, const MatchingParams& params) {
    PreparedTemplate p;
    p.points = templatePoints(t);
    p.silhouette = t.silhouette;
    p.body = t.body;
    if (!p.body.empty()) {
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (const auto* set : {&p.silhouette, &p.body})
            for (const Eigen::Vector3f& q : *set)
                lo = std::min(lo, q.z()), hi = std::max(hi, q.z());
        p.depth_mm = hi > lo ? hi - lo : 0.0;
    }
    p.symmetry = t.symmetry;
    p.min_overlap_percent = t.min_overlap_percent.value_or(params.min_overlap_percent);
    p.max_error_mm = t.max_error_mm.value_or(params.max_error_mm);
    const double cell_mm2 = std::abs(t.map.grid.x_spacing_mm * t.map.grid.y_spacing_mm);
    p.footprint_mm2 = cell_mm2 * countValid(t.map);
    if (p.points.empty()) return p;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3f& x : p.points) {
        sum += x.cast<double>();
        sq += x.cast<double>() * x.cast<double>().transpose();
    }
    p.centroid = sum / p.points.size();
    p.covariance = sq / p.points.size() - p.centroid * p.centroid.transpose();
    std::vector<uint32_t> order(p.points.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937 rng(kSubsetSeed);
    std::shuffle(order.begin(), order.end(), rng);
    auto take = [&](int n, std::vector<Eigen::Vector3d>& out) {
        const std::size_t m = std::min<std::size_t>(n, order.size());
        for (std::size_t i = 0; i < m; ++i)
            out.push_back(p.points[order[i]].cast<double>() - p.centroid);
    };
    take(params.coarse_points, p.coarse);
    take(params.coarse_icp_points, p.coarse_icp);
    // The fine set: a share of footprint-boundary cells, the rest uniform. On flat tops
    // (normals all along z) only the boundary constrains x, y and yaw, through
    // the point-to-point pull of (1); a uniform sample would hold ~5 % boundary
    // points, so the boundary is oversampled (normal-space sampling in spirit,
    // Rusinkiewicz & Levoy 2001: balance the constraints, not the area).
    const std::vector<uint32_t> edge = boundaryCells(t.map, rng);
    const std::size_t n_edge = std::min<std::size_t>(
        edge.size(), static_cast<std::size_t>(params.fine_boundary_fraction * params.fine_points));
    p.fine_outline = static_cast<int>(n_edge);
    for (std::size_t i = 0; i < n_edge; ++i) {
        const Point3f& q = t.map[edge[i]];
        p.fine.push_back(Eigen::Vector3d(q.x, q.y, q.z) - p.centroid);
    }
    take(params.fine_points - static_cast<int>(n_edge), p.fine);
    return p;
}

// Why few hypotheses suffice.
// yaw_sweep: a part resting on the plate on the face its template was taught
// on differs from the template by a yaw and a translation. The translation is
// fixed by the centroids (same visible surface). The yaw is swept in steps of
// yaw_step_deg (15°: the true yaw is within 7.5° of a hypothesis, well inside
// the basin of the point-to-plane ICP, measured ~±25° on the test parts), plus
// the two principal-axis yaws (exact for elongated parts). The quick score
// ranks the basin of the true yaw first or second; the runner-up is typically
// the 180° flip of a near-symmetric footprint, so 3 candidates refined by a
// short ICP decide between them on the full relief.
// principal_axes: a general view of the same surface: R = E_Q S E_T^T matches
// the principal frames; the axis signs S are ambiguous (4 proper rotations),
// so 4 hypotheses cover every case with distinct eigenvalues.
std::vector<CentredPose> coarseHypotheses(const PreparedTemplate& t, const ClusterView& cluster,
                                          const MatchingParams& params) {
    std::vector<Hypothesis> hyps;
    const double sigma = 0.25 * params.icp_distance_start_mm;
    auto add = [&](const Eigen::Quaterniond& q) {
        CentredPose pose{q, cluster.centroid};
        hyps.push_back({quickScore(t.coarse, cluster, pose, sigma), pose});
    };
    if (params.coarse_method == "principal_axes") {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> et(t.covariance), eq(cluster.covariance);
        const Eigen::Matrix3d Et = et.eigenvectors(), Eq = eq.eigenvectors();
        for (int k = 0; k < 4; ++k) {
            Eigen::Vector3d s(k & 1 ? -1 : 1, k & 2 ? -1 : 1, 1);
            Eigen::Matrix3d R = Eq * s.asDiagonal() * Et.transpose();
            if (R.determinant() < 0) s.z() = -1, R = Eq * s.asDiagonal() * Et.transpose();
            add(Eigen::Quaterniond(R));
        }
    } else {
        const int steps = std::max(1, static_cast<int>(std::lround(360.0 / params.yaw_step_deg)));
        for (int k = 0; k < steps; ++k) {
            add(Eigen::Quaterniond(
                Eigen::AngleAxisd(2 * M_PI * k / steps, Eigen::Vector3d::UnitZ())));
        }
        const auto [at, anis_t] = majorAxisXY(t.covariance);
        const auto [aq, anis_q] = majorAxisXY(cluster.covariance);
        if (std::min(anis_t, anis_q) > 1.2) {  // a defined major axis on both sides
            for (double flip : {0.0, M_PI}) {
                add(Eigen::Quaterniond(
                    Eigen::AngleAxisd(aq - at + flip, Eigen::Vector3d::UnitZ())));
            }
        }
    }
    // Best first; equal scores keep their generation order (deterministic).
    std::stable_sort(hyps.begin(), hyps.end(),
                     [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
    // Non-maximum suppression: one hypothesis per ICP basin.
    const double min_separation = 1.5 * params.yaw_step_deg * M_PI / 180.0;
    std::vector<CentredPose> out;
    for (const Hypothesis& h : hyps) {
        if (static_cast<int>(out.size()) >= params.coarse_candidates) break;
        bool distinct = true;
        for (const CentredPose& o : out)
            distinct = distinct && o.q.angularDistance(h.pose.q) > min_separation;
        if (distinct) out.push_back(h.pose);
    }
    return out;
}

double overlapBoundFromAreas(const PreparedTemplate& t, double cluster_footprint_mm2) {
    // Any pose: N_A <= min(|T|, |C|) and W*H - N_NaN = |T u C| >= max(|T|, |C|), so
    // OF (3) <= 100 min/max of the footprint areas.
    if (!(t.footprint_mm2 > 0 && cluster_footprint_mm2 > 0)) return 100.0;
    return 100.0 * std::min(t.footprint_mm2, cluster_footprint_mm2) /
           std::max(t.footprint_mm2, cluster_footprint_mm2);
}

bool areasAllowOverlap(const PreparedTemplate& t, double cluster_footprint_mm2) {
    // Below the threshold the pair cannot be a candidate: most pairs of a
    // database of different sizes.
    return overlapBoundFromAreas(t, cluster_footprint_mm2) >= t.min_overlap_percent - 5.0;
}

Alignment alignTemplate(const PreparedTemplate& t, const ClusterView& cluster,
                        const MatchingParams& params, double ef_to_beat_mm) {
    Alignment out;
    if (t.fine.empty() || !cluster.ok) {
        out.message = t.fine.empty() ? "template has no points" : "cluster view is not usable";
        return out;
    }
    if (!areasAllowOverlap(t, cluster.footprint_mm2)) {
        out.message = "footprint areas bound OF to " +
                      std::to_string(overlapBoundFromAreas(t, cluster.footprint_mm2)) + " %";
        return out;
    }
    IcpOptions coarse_opt;
    coarse_opt.max_iterations = params.coarse_icp_iterations;
    coarse_opt.gate_start_mm = params.icp_distance_start_mm;
    coarse_opt.gate_end_mm = std::min(params.icp_distance_end_mm, params.icp_distance_start_mm);
    coarse_opt.gate_shrink = params.icp_distance_shrink;
    IcpSummary best;
    best.score = -1.0;
    const std::vector<CentredPose> hyps = coarseHypotheses(t, cluster, params);
    std::vector<Correspondence> corr;
    for (const CentredPose& h : hyps) {
        IcpSummary s = alignIcp(t.coarse_icp, cluster, h, coarse_opt);
        // A short ICP can wreck a hypothesis: on a flat top nothing but the
        // few points off the footprint holds x, y and yaw, and a near
        // Gauss-Newton step along that weak direction can jump centimetres (a
        // flat square 2 cells narrower than its template: score 0.90 -> 0.31,
        // or no inliers at all). If it lost more than half the score the
        // hypotheses are ranked with (or every inlier), the start is the
        // better coarse pose; the fine ICP, whose outline residual holds x, y
        // and yaw, goes on from it. Smaller losses are common on flat parts
        // and harmless: keeping the start there too changed 159 of 455 poses
        // in `eval --scenes 100`, none for the better on balance.
        IcpSummary start;
        start.pose = h;
        start.gate_mm = coarse_opt.gate_start_mm / 2;  // the fine ICP starts at the coarse gate
        start.inliers = associate(t.coarse_icp, cluster, h, coarse_opt.gate_end_mm,
                                  coarse_opt.gate_end_mm / 2, corr, &start.score);
        if (start.inliers > 0 && (s.inliers == 0 || s.score < 0.5 * start.score)) s = start;
        if (s.inliers > 0 && s.score > best.score) best = s;
    }
    out.hypotheses = static_cast<int>(hyps.size());
    if (best.score < 0.0) {
        out.message = "no coarse hypothesis could be refined";
        return out;
    }
    const Eigen::Isometry3d T_coarse = toWorldPart(best.pose, t.centroid);
    const DisparityMap coarse_dm = computeDisparity(t.points, T_coarse, cluster);
    if (coarse_dm.overlap_percent < t.min_overlap_percent - params.coarse_reject_margin_percent) {
        out.usable = coarse_dm.ok;
        out.icp_rms_mm = best.rms_mm;
        out.disparity = coarse_dm;
        out.T_world_part = canonicalPose(T_coarse, t.symmetry);
        out.message = "rejected after the coarse stage (OF far below the threshold)";
        return out;
    }
    IcpOptions fine_opt = coarse_opt;
    fine_opt.max_iterations = params.icp_max_iterations;
    fine_opt.gate_start_mm =
        std::clamp(2.0 * best.gate_mm, fine_opt.gate_end_mm, coarse_opt.gate_start_mm);
    fine_opt.translation_tol_mm = params.icp_translation_tol_mm;
    fine_opt.rotation_tol_rad = params.icp_rotation_tol_deg * M_PI / 180.0;
    if (t.symmetry.kind == Symmetry::Kind::kContinuous) fine_opt.free_axis = t.symmetry.axis;
    if (params.fine_outline) fine_opt.outline_points = t.fine_outline;
    // A pair that no further round can make a candidate stops at the check
    // (MatchingParams::fine_check_round); one that passes runs on unchanged.
    DisparityMap at_check;
    std::string why_stopped;
    fine_opt.check_round = params.fine_check_round;
    fine_opt.check = [&](const CentredPose& pose) {
        at_check = computeDisparity(t.points, toWorldPart(pose, t.centroid), cluster);
        if (at_check.overlap_percent <
                t.min_overlap_percent - params.fine_check_overlap_margin_percent ||
            at_check.error_mm > params.fine_check_error_factor * t.max_error_mm) {
            why_stopped = "OF or EF out of a candidate's reach";
        } else if (at_check.error_mm > ef_to_beat_mm) {
            why_stopped = "EF out of reach of the cluster's first candidate";
        }
        return why_stopped.empty();
    };
    const IcpSummary fine = alignIcp(t.fine, cluster, best.pose, fine_opt);
    if (fine.stopped) {
        out.usable = at_check.ok;
        out.iterations = fine.iterations;
        out.icp_rms_mm = fine.rms_mm;
        out.T_world_part = canonicalPose(toWorldPart(fine.pose, t.centroid), t.symmetry);
        out.disparity = std::move(at_check);
        out.message = "stopped after " + std::to_string(fine.iterations) + " fine rounds (" +
                      why_stopped + ")";
        return out;
    }
    out.iterations = fine.iterations;
    out.converged = fine.converged;
    out.icp_rms_mm = fine.rms_mm;
    out.message = fine.message;
    if (fine.inliers == 0) return out;
    out.usable = true;
    const Eigen::Isometry3d T = toWorldPart(fine.pose, t.centroid);
    out.disparity = computeDisparity(t.points, T, cluster);
    out.T_world_part = canonicalPose(T, t.symmetry);
    return out;
}

}  // namespace pickcell
