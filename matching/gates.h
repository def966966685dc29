// The tests that decide whether an identified part may be picked (cover,
// crowding, shadows, the clear rule, other parts' models) and the pieces of
// a part its aligned winner explains. Internal to matchClusters (match.cpp).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/range_map.h"
#include "matching/align.h"
#include "matching/cluster_view.h"
#include "matching/cover_check.h"
#include "matching/match.h"
#include "matching/matching_params.h"
#include "templates/template.h"

namespace pickcell {

// Two picks of one part kind whose templates' centres are closer than this
// are one part (fragments of it): no two real parts are that close.
constexpr double kSamePartMm = 3.0;

// The pick of cluster `cluster` by template t_index at the score's pose.
Pick makePick(int cluster, int t_index, const Template& t, const TemplateScore& s,
              const ClusterView& view);

// True if a cell of `cells` lies within `margin` cells of the map's edge.
bool nearEdge(const RangeMap& scene, const CellIndices& cells, int margin);

// The aligned winner's top surfaces per footprint cell: of its scanned
// points (templateTop), and of its model silhouette with the body it reaches
// out with when tipped (outlineTop; empty if the template has no silhouette).
struct WinnerTop {
    FootprintTop scanned, silhouette;
};

// The aligned winner's top surfaces.
WinnerTop winnerTop(const RangeMap& scene, const GridProjection& projection,
                    const PreparedTemplate& p, const Eigen::Isometry3d& T_world_part);

// True if the aligned winner explains enough of `cells` (cover_check.h).
bool explains(const RangeMap& scene, const WinnerTop& top, double up, const CellIndices& cells,
              const MatchingParams& params);

// An unselected cluster, not one of `own_fragments`, that the aligned winner
// explains: a piece of the part that segmentation found under another
// cluster. -1 if none.
int hiddenPiece(const RangeMap& scene, const WinnerTop& top, double up,
                const UnselectedClusters& unselected, const std::vector<CellBox>& unselected_box,
                const std::vector<int>& own_fragments, const MatchingParams& params);

// An identified part's aligned model, its top per cell (modelOverCells):
// outlineTop of its silhouette and body, or its scanned points.
struct PosedModel {
    int cluster = -1;  // MatchResult::clusters index; -1: a reviewed unselected cluster
    std::string part;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    FootprintTop top;
    CellBox box;
    bool identified = true;  // of a match; false: a candidate of a cluster left unassigned
};

// The model of `part` posed at T_world_part (its outlineOf points).
PosedModel posedModel(const RangeMap& scene, const GridProjection& projection,
                      const PreparedTemplate& p, const std::string& part,
                      const Eigen::Isometry3d& T_world_part, int cluster);

// Withholds every pick (a match neither covered nor otherwise withheld)
// under another part's posed model by more than max_covered_cells cells
// (MatchingParams::model_cover_check). A model of the same part within
// kSamePartMm is the part itself (another piece of it, aligned alike).
void withholdUnderModels(const RangeMap& scene, const std::vector<PosedModel>& models,
                         std::vector<ClusterMatch>& clusters, const MatchingParams& params);

// Why a pick may be covered under crowding_check unidentified (its posed
// model `mine` among `models`), empty if it is not: a surface higher than its
// outline close to it (crowdingCells) that is in none of `own_pieces` (sorted:
// the clusters the match took as pieces of its part, each explained by its
// winner) and that no other identified part's model holds (a model top
// within a cell of it, within cover_margin_mm of its height), or another
// posed model within crowding_model_reach_cells of its own and higher
// (modelNearOverCells). Sets m.crowding_cells.
std::string crowdedByUnidentifiedReason(const RangeMap& scene, const ClusterView& view,
                                        const PreparedTemplate& p, const CellIndices& own_pieces,
                                        ClusterMatch& m, const PosedModel& mine,
                                        const std::vector<PosedModel>& models,
                                        const MatchingParams& params);

// Why an identified part must not be picked (something lies or may lie over
// it), empty if nothing does.
std::string coverReason(const CoverCheck& cover, int hidden_piece, const MatchingParams& params);

// Why the aligned part may be covered although no cover test found a surface
// over it: another surface higher than its outline close to it (a neighbour
// over or pressed against a flank). Empty if none; sets m.crowding_cells.
std::string crowdedReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                          ClusterMatch& m, const MatchingParams& params);

// Why the aligned part may be covered in the dark: unseen cells of it in a
// shadow that reaches a higher surface (darkContactCells). Empty if none; sets
// m.dark_contact_cells.
std::string darkContactReason(const RangeMap& scene, const ClusterView& view,
                              const PreparedTemplate& p, ClusterMatch& m,
                              const MatchingParams& params);

// A match that overrules segmentation's occlusion judgment (a reviewed
// cluster, or fragments joined to their cluster) is picked only if the part
// is in the clear: not crowded, little of it unseen, and no shadow on it that
// reaches a higher surface (a joined or reviewed match's shadows, with
// joined_dark_contact or reviewed_dark_contact and dark_contact_check
// unidentified, and its crowding with crowding_check unidentified, are left
// to the test of every pick). Empty if it is; sets
// m.crowding_cells and m.dark_contact_cells.
std::string clearReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                        ClusterMatch& m, const MatchingParams& params);

}  // namespace pickcell
