#pragma once
// Fine alignment: point-to-plane ICP on the cluster's organised grid, solved
// with Ceres on SE(3) (quaternion manifold x R^3).
#include <Eigen/Geometry>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "matching/cluster_view.h"
#include "matching/icp_cost.h"

namespace pickcell {

// Pose of a centred template: p' = q * a + t, a = p - c (c: template centroid),
// so t is where the template centroid lands, mm.
struct CentredPose {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct IcpOptions {
    int max_iterations = 40;           // association + solve rounds
    double gate_start_mm = 4.0;        // correspondence gate of round 0, mm
    double gate_end_mm = 0.5;          // floor of the gate, mm
    double gate_shrink = 0.7;          // gate_k = max(end, start * shrink^k)
    double translation_tol_mm = 1e-3;  // convergence: update below both tolerances ...
    double rotation_tol_rad = 1.7e-5;  // ... once the gate has reached its floor
    int min_correspondences = 16;      // fewer accepted pairs: the alignment failed
    // Continuous symmetry axis (template frame), or zero: the rotation about it
    // is unobservable, so it is left out of the convergence test.
    Eigen::Vector3d free_axis = Eigen::Vector3d::Zero();
    // The first outline_points points of the template lie on its footprint's
    // outline: besides their surface residual they are held to the cluster's
    // outline by its signed outline distance, from both sides (icp.cpp), so
    // that the footprints cannot slide within each other's slack.
    int outline_points = 0;
    // After check_round rounds without convergence, check(pose) is asked once
    // whether to go on; false ends the ICP there (IcpSummary::stopped). It
    // runs inside the one solve, so an ICP that goes on is the same as one
    // never checked.
    int check_round = 0;  // 0 = never
    std::function<bool(const CentredPose&)> check;

    bool IsValid(std::string* error) const;
};

struct IcpSummary {
    bool converged = false;
    bool stopped = false;  // IcpOptions::check said not to go on
    int iterations = 0;
    int inliers = 0;  // accepted correspondences of the final pose
    double rms_mm = std::numeric_limits<double>::infinity();  // of the accepted residuals
    double gate_mm = 0.0;                                     // gate of the last round
    // Mean over all points of the Cauchy weight 1 / (1 + (e / (gate_end/2))^2)
    // of on-surface pairs: coverage and closeness in one number, for ranking
    // hypotheses of one template.
    double score = 0.0;
    CentredPose pose;
    std::string message = "alignIcp was not called";
};

// One association of every point at `pose`: fills corr (a.size() +
// outline_points entries: one per point, then the outline residual of each
// outline point) and returns the number accepted (|r| <= gate). Weights:
// Cauchy IRLS with scale gate / 2, so the loss tightens as the gate shrinks.
// `score` as in IcpSummary.
int associate(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
              const CentredPose& pose, double gate_mm, double score_scale_mm,
              std::vector<Correspondence>& corr, double* score = nullptr, int outline_points = 0);

IcpSummary alignIcp(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
                    const CentredPose& initial, const IcpOptions& options);

}  // namespace pickcell
