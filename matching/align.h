#pragma once
// One template against one cluster: coarse hypotheses without an initial
// guess, a short ICP per hypothesis, the fine ICP from the best, then the
// disparity map (method.md §4).
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "matching/cluster_view.h"
#include "matching/cover_check.h"
#include "matching/disparity.h"
#include "matching/icp.h"
#include "matching/matching_params.h"
#include "templates/template.h"

namespace pickcell {

// A template ready for matching; built once, shared by every cluster.
struct PreparedTemplate {
    std::vector<Eigen::Vector3f> points;      // every point, template frame, mm
    std::vector<Eigen::Vector3f> silhouette;  // Template::silhouette (may be empty)
    std::vector<Eigen::Vector3f> body;        // Template::body (may be empty)
    double depth_mm = 0.0;  // highest minus lowest z of silhouette and body (0 without body)
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    // Centred (p - centroid) subsets, nested prefixes of one seeded shuffle:
    // a uniform sample of a uniformly sampled surface, the same every run.
    std::vector<Eigen::Vector3d> coarse, coarse_icp, fine;
    int fine_outline = 0;  // the first fine points lie on the footprint's outline
    Symmetry symmetry;
    double min_overlap_percent = 70.0;  // the template's OF threshold
    double max_error_mm = 1.0;          // the template's EF limit
    double footprint_mm2 = 0.0;         // area of its organised cells (0: unknown, no map grid)

    // The points the gates take for the part's whole top: its model
    // silhouette if the template has one, else its scanned points.
    const std::vector<Eigen::Vector3f>& outline() const {
        return silhouette.empty() ? points : silhouette;
    }
    // Its model silhouette and body (empty if it has no silhouette): the
    // part seen from above at any tilt, where the tests of what lies over
    // it look (checkCover, posedModel) and what it explains (winnerTop).
    // The tests of what lies beside it (crowding, dark contact,
    // continuation) keep to its top, outline(): a tipped part's lower edge
    // is low, and a neighbour beside it higher than that edge is no sign of
    // cover (with the body in those too, seeds 1-100 gave 370 picks, not
    // 392: the lost ones all right picks).
    PartOutline modelOutline() const { return PartOutline(silhouette, &body, depth_mm); }
};
PreparedTemplate prepareTemplate(const Template& t, const MatchingParams& params);

// The highest OF (%) the template can reach on a cluster of this footprint
// (mm^2), whatever the pose, from the areas alone (100 if either is unknown:
// 0); align.cpp says why the bound holds.
double overlapBoundFromAreas(const PreparedTemplate& t, double cluster_footprint_mm2);
// False if that bound keeps the pair below the template's threshold (less a
// 5-point allowance for sampling): such a pair is not aligned.
bool areasAllowOverlap(const PreparedTemplate& t, double cluster_footprint_mm2);

// Ranked (best first) initial poses, at most params.coarse_candidates.
std::vector<CentredPose> coarseHypotheses(const PreparedTemplate& t, const ClusterView& cluster,
                                          const MatchingParams& params);

struct Alignment {
    bool usable = false;     // the fine ICP produced a pose (it may still be wrong: see OF/EF)
    bool converged = false;  // the fine ICP met its tolerances
    int iterations = 0;      // fine ICP rounds
    int hypotheses = 0;      // coarse hypotheses refined
    double icp_rms_mm = std::numeric_limits<double>::infinity();
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();  // canonical if symmetric
    DisparityMap disparity;
    std::string message = "alignTemplate was not called";
};
// ef_to_beat_mm: a fine ICP whose EF at the check (MatchingParams::
// fine_check_round) is above it stops there, as one that cannot win.
Alignment alignTemplate(const PreparedTemplate& t, const ClusterView& cluster,
                        const MatchingParams& params,
                        double ef_to_beat_mm = std::numeric_limits<double>::infinity());

// T_world_part of a centred pose: p' = R (p - c) + t  =>  [R | t - R c].
Eigen::Isometry3d toWorldPart(const CentredPose& pose, const Eigen::Vector3d& centroid);

}  // namespace pickcell
