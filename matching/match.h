#pragma once
// Identification and pick poses for every selected cluster (method.md §4):
// every template is aligned to every cluster, the templates with
// OF >= threshold form the candidate set M, the lowest EF in M wins; an empty
// M leaves the cluster unassigned and without a pick.
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "core/range_map.h"
#include "matching/cover_check.h"
#include "matching/disparity.h"
#include "matching/matching_params.h"
#include "templates/template.h"

namespace pickcell {

// One template against one cluster.
struct TemplateScore {
    int template_index = -1;
    bool usable = false;     // the ICP produced a pose
    bool converged = false;  // ... and met its tolerances
    bool candidate = false;  // in M: usable, OF >= its threshold and not contradicted
    // The sensor saw a surface farther than the aligned template over more
    // than max_seen_through_percent of its footprint: the part cannot be
    // there; or, as the winner, its cluster went on past its outline
    // (continued_percent).
    bool contradicted = false;
    CoverCheck cover;  // of the aligned template (computed for OF >= threshold only)
    // Share of the ring around the aligned outline where the cluster goes on
    // at the outline's height (continuedCells), %: computed for the
    // templates that won a ranking, 0 for the others. Above
    // max_continued_percent the template is contradicted.
    double continued_percent = 0.0;
    int iterations = 0;
    double overlap_percent = 0.0;                               // OF, %
    double error_mm = std::numeric_limits<double>::infinity();  // EF, mm
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();
    std::string message = "not aligned";
};

struct Pick {
    int cluster = -1;
    int template_index = -1;
    std::string part;
    int template_id = 0;
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();  // p_world = T * p_template
    // R = Rz(yaw) Ry(pitch) Rx(roll), radians (matching/pose.h).
    double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
    double d_xy_mm = 0.0;                          // sqrt(Tx^2 + Ty^2)
    std::vector<Eigen::Isometry3d> T_world_grasp;  // each template grasp through the pose
    double overlap_percent = 0.0, error_mm = 0.0;
    double top_z_mm = 0.0;  // highest point of the cluster, for "topmost first"
    int covered_cells = 0;  // of the aligned template under another surface (cover_check.h)
};

struct ClusterMatch {
    bool assigned = false;  // identified: a template won (method.md §4)
    bool covered = true;    // something lies (or may lie, unseen) over the identified part: no pick
    bool at_edge = true;    // the cluster touches the scan's edge (may be cut): no pick
    int same_part_as = -1;  // another cluster of the same part carries its pick
    // Another template of the part fits as well at a pose too far from the
    // winner's (MatchingParams::pose_consensus_mm): identified, no pick.
    bool pose_uncertain = false;
    // The match is of the cluster together with all its fragments (one part
    // split by segmentation): scores, pick and disparity are the union's.
    bool joined_fragments = false;
    // An unselected cluster (UnselectedClusters::cells index) the winning
    // template explains although it is no piece of this match: a piece of the
    // part under another cluster, so the part is covered. -1 if none. One
    // that lies under nothing but this match's own clusters (this one and
    // joined_clusters: a knob's foot under its head, which segmentation
    // split in two) is the part's own lower piece instead: it joins
    // joined_unselected and the match passes the clear rule.
    int hidden_piece = -1;
    // Pieces of the part beyond fragments: other input clusters and
    // unselected clusters (UnselectedClusters::cells index) this match took
    // as pieces of its part (MatchingParams::join_neighbours, and the shared
    // fragments of a joined_fragments match); scores, pick and disparity are
    // then those of the union (not of own lower pieces: hidden_piece).
    std::vector<int> joined_clusters, joined_unselected;
    bool joined_neighbours = false;
    // This input cluster is a piece of the part matched with input cluster
    // piece_of (which lists it in joined_clusters); -1 if not.
    int piece_of = -1;
    // An unselected cluster (UnselectedClusters::cells index) that this match
    // reviewed and found in the clear (MatchingParams::review_occluded), -1
    // for the clusters matchClusters was given.
    int reviewed = -1;
    // crowdingCells of the winner, where checked (MatchingParams::crowding_check,
    // and every joined or reviewed match; under unidentified, the cells no
    // other identified model holds); darkContactCells of a joined or
    // reviewed winner that is neither crowded nor too unseen.
    int crowding_cells = 0;
    int dark_contact_cells = 0;
    std::string reason = "not matched";
    std::vector<TemplateScore> scores;  // one per template, in template order
    Pick pick;                          // meaningful if assigned; a pick if also !withheld()
    DisparityMap disparity;             // of the winning template

    // Identified or not, a reason not to pick it: covered, at the edge or
    // its pose uncertain.
    bool withheld() const { return covered || at_edge || pose_uncertain; }
};

struct MatchResult {
    bool ok = false;
    std::string message = "matchClusters was not called";
    // One per input cluster, then one per reviewed unselected cluster found
    // in the clear (ClusterMatch::reviewed), in unselected order.
    std::vector<ClusterMatch> clusters;
    std::vector<Pick> picks;  // assigned clusters neither covered nor at the edge, in pick order
    // Per unselected cluster (UnselectedClusters::cells order) under
    // review_occluded: what its review decided, "part (OF x): reason", for
    // the log; empty without review.
    std::vector<std::string> review_outcomes;
    int alignments = 0;
    double seconds = 0.0;  // wall time
};

// The clusters segmentation did not select (they lie under others), which the
// matcher still uses: as fragments to join, and as evidence of cover.
struct UnselectedClusters {
    std::vector<CellIndices> cells;  // each unselected cluster
    // Per matched cluster: the unselected clusters (indices into cells) under
    // it and under nothing else (segmentation's SegmentedCluster::fragments).
    std::vector<std::vector<int>> fragments_of;
    // Per matched cluster: the unselected clusters under it and under other
    // clusters too (a part's piece that a neighbour beside it seems to cover,
    // or a part under several): tried as pieces of its part first.
    std::vector<std::vector<int>> shared_fragments_of;
    // Per unselected cluster: the unselected clusters under it and under
    // nothing else, its own pieces when it is reviewed (no hidden piece).
    std::vector<std::vector<int>> unselected_fragments_of;
    // Per unselected cluster: the clusters segmentation found over it, as
    // indices into matchClusters' clusters and into cells. Empty vectors (not
    // given): nothing is known over it, and no hidden piece becomes an own
    // piece (ClusterMatch::hidden_piece).
    std::vector<std::vector<int>> over_selected, over_unselected;
};

// All template x cluster pairs on params.threads workers (TBB). Each pair is
// computed independently and deterministically into its own slot, so the result
// does not depend on the thread count.
//
// With params.join_fragments, a cluster c with fragments (pieces of the same
// part split by its own step, like a standing arm's top edge over its base, or
// a part c lies on) is also matched together with all of them; that union
// replaces c when its winner explains c and every fragment on its own
// (explainedPercent >= fragment_explained_percent), else c is matched alone.
// Whichever wins, if its template also explains another unselected cluster,
// that is a piece of the part lying under something else: covered, no pick
// (unless it lies under nothing but the match's own clusters: then it is
// the part's own lower piece, joined). A joined part is picked only in the
// clear (matching_params.h).
//
// With params.join_neighbours, a cluster that stays unidentified is then
// matched together with each unidentified cluster it touches, selected or
// not, and with all of them at once (pieceUnions); the union whose winner
// explains every piece (most pieces first, then lowest EF) replaces it,
// picked only in the clear. Last, every unidentified cluster that an
// identified match's winner explains is a piece of that part (piece_of): one
// part, one match.
//
// With params.review_occluded every unselected cluster is matched as well; one
// whose winner passes every test of a selected cluster and is in the clear
// (crowdingCells none, at most clear_max_unseen_percent unseen,
// darkContactCells none) is appended to
// the result as a cluster of its own, unless a selected cluster's match took
// it as a fragment or as a hidden piece; a test of every pick that withholds
// it later (shadows, crowding, other models) removes it again.
//
// With params.model_cover_check, last, no pick lies under another identified
// part's aligned model (modelOverCells; the candidates of an ambiguous
// cluster count as identified parts). With crowding_check unidentified, the
// crowding of every pick (joined and reviewed ones too) is judged then as
// well, against those models (crowdedByUnidentifiedReason, gates.h).
MatchResult matchClusters(const RangeMap& scene, const std::vector<CellIndices>& clusters,
                          const std::vector<Template>& templates, const MatchingParams& params,
                          const UnselectedClusters& unselected = {});

}  // namespace pickcell
