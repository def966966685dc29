#include "matching/gates.h"

#include <algorithm>
#include <cmath>

#include "matching/pose.h"

namespace pickcell {

namespace {

// Model `o` holds scene cell i: a top of it within one cell, within
// margin_mm of the surface's height there (up * z).
bool holds(const RangeMap& scene, const PosedModel& o, CellIndex i, double up, double margin_mm) {
    const double z = up * scene[i].z;
    const int row = scene.rowOf(i), col = scene.colOf(i);
    for (int r = std::max(0, row - 1); r <= std::min(scene.rows() - 1, row + 1); ++r)
        for (int c = std::max(0, col - 1); c <= std::min(scene.cols() - 1, col + 1); ++c) {
            const auto t = o.top.find(scene.index(r, c));
            if (t != o.top.end() && std::abs(t->second - z) <= margin_mm) return true;
        }
    return false;
}

bool samePart(const PosedModel& a, const PosedModel& b) {
    return a.part == b.part && (a.centre - b.centre).norm() < kSamePartMm;
}

// Another part's model than `mine` (not its match's, not a piece of the same
// part), its box meeting `near`.
bool otherPartNear(const PosedModel& other, const PosedModel& mine, const CellBox& near) {
    return other.cluster != mine.cluster && !samePart(other, mine) && boxesOverlap(near, other.box);
}

// A model's box grown by `reach` cells: a model that far beside it counts too.
CellBox grownBox(const PosedModel& m, int reach) {
    return m.box.empty() ? m.box : m.box.grown(reach);
}

// Where the match that posed a model is, for a reason.
std::string whereOf(const PosedModel& m) {
    return m.cluster >= 0 ? "cluster " + std::to_string(m.cluster)
                          : std::string("an unselected cluster");
}

}  // namespace

Pick makePick(int cluster, int t_index, const Template& t, const TemplateScore& s,
              const ClusterView& view) {
    Pick p;
    p.cluster = cluster;
    p.template_index = t_index;
    p.part = t.part;
    p.template_id = t.id;
    p.T_world_part = s.T_world_part;
    const Eigen::Vector3d rpy = rollPitchYaw(s.T_world_part.linear());
    p.roll_rad = rpy.x(), p.pitch_rad = rpy.y(), p.yaw_rad = rpy.z();
    p.d_xy_mm = s.T_world_part.translation().head<2>().norm();
    for (const Eigen::Isometry3d& g : t.grasps) p.T_world_grasp.push_back(s.T_world_part * g);
    p.overlap_percent = s.overlap_percent;
    p.error_mm = s.error_mm;
    p.top_z_mm = view.top_z;
    return p;
}

bool nearEdge(const RangeMap& scene, const CellIndices& cells, int margin) {
    if (margin <= 0) return false;
    for (CellIndex i : cells) {
        const int r = scene.rowOf(i), c = scene.colOf(i);
        if (r < margin || c < margin || r >= scene.rows() - margin || c >= scene.cols() - margin)
            return true;
    }
    return false;
}

WinnerTop winnerTop(const RangeMap& scene, const GridProjection& projection,
                    const PreparedTemplate& p, const Eigen::Isometry3d& T_world_part) {
    WinnerTop w;
    w.scanned = templateTop(scene, projection, p.points, T_world_part);
    if (!p.silhouette.empty())
        w.silhouette = outlineTop(scene, projection, p.modelOutline(), T_world_part);
    return w;
}

bool explains(const RangeMap& scene, const WinnerTop& top, double up, const CellIndices& cells,
              const MatchingParams& params) {
    return explainedPercent(scene, top.scanned, up, cells, params.cover_margin_mm,
                            top.silhouette.empty() ? nullptr : &top.silhouette) >=
           params.fragment_explained_percent;
}

int hiddenPiece(const RangeMap& scene, const WinnerTop& top, double up,
                const UnselectedClusters& unselected, const std::vector<CellBox>& unselected_box,
                const std::vector<int>& own_fragments, const MatchingParams& params) {
    // The footprint's box, a cheap test before explainedPercent.
    const CellBox reach = (top.silhouette.empty() ? top.scanned : top.silhouette).box();
    for (int h = 0; h < static_cast<int>(unselected.cells.size()); ++h) {
        const bool own =
            std::find(own_fragments.begin(), own_fragments.end(), h) != own_fragments.end();
        if (own || !boxesOverlap(reach, unselected_box[h])) continue;
        if (explains(scene, top, up, unselected.cells[h], params)) return h;
    }
    return -1;
}

PosedModel posedModel(const RangeMap& scene, const GridProjection& projection,
                      const PreparedTemplate& p, const std::string& part,
                      const Eigen::Isometry3d& T_world_part, int cluster) {
    PosedModel m;
    m.cluster = cluster;
    m.part = part;
    m.centre = T_world_part * p.centroid;
    m.top = p.silhouette.empty() ? templateTop(scene, projection, p.points, T_world_part)
                                 : outlineTop(scene, projection, p.modelOutline(), T_world_part);
    m.box = m.top.box();
    return m;
}

void withholdUnderModels(const RangeMap& scene, const std::vector<PosedModel>& models,
                         std::vector<ClusterMatch>& clusters, const MatchingParams& params) {
    const int reach = params.model_cover_unseen_reach_cells;
    for (const PosedModel& mine : models) {
        if (mine.cluster < 0) continue;
        ClusterMatch& m = clusters[static_cast<std::size_t>(mine.cluster)];
        const CellBox near = grownBox(mine, reach);
        if (!m.assigned || m.withheld()) continue;
        for (const PosedModel& other : models) {
            if (!otherPartNear(other, mine, near)) continue;
            int over = modelOverCells(mine.top, other.top, params.cover_margin_mm);
            if (reach > 0)
                over = std::max(over, modelNearOverUnseenCells(scene, mine.top, other.top, reach,
                                                               params.cover_margin_mm));
            if (over <= params.max_covered_cells) continue;
            m.covered = true;
            m.reason = "covered: the model of the " + other.part + " identified in " +
                       whereOf(other) + " lies over " + std::to_string(over) + " of its cells";
            break;
        }
    }
}

std::string coverReason(const CoverCheck& cover, int hidden_piece, const MatchingParams& params) {
    const std::string of = " of its " + std::to_string(cover.footprint_cells) + " cells";
    if (cover.covered_cells > params.max_covered_cells)
        return "covered: another surface lies over " + std::to_string(cover.covered_cells) + of;
    if (cover.percentOfFootprint(cover.unseen_cells) > params.max_unseen_percent)
        return "may be covered: the sensor saw nothing in " + std::to_string(cover.unseen_cells) +
               of;
    if (hidden_piece >= 0)
        return "covered: a piece of it (unselected cluster " + std::to_string(hidden_piece) +
               ") lies under another cluster";
    return "";
}

std::string crowdedReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                          ClusterMatch& m, const MatchingParams& params) {
    const TemplateScore& s = m.scores[m.pick.template_index];
    const std::vector<Eigen::Vector3f>& outline = p.outline();
    m.crowding_cells = crowdingCells(scene, view, outline, s.T_world_part, params.clearance_cells,
                                     params.cover_margin_mm);
    if (m.crowding_cells == 0) return "";
    return "may be covered: another surface is higher than its outline in " +
           std::to_string(m.crowding_cells) + " cells close to it";
}

std::string crowdedByUnidentifiedReason(const RangeMap& scene, const ClusterView& view,
                                        const PreparedTemplate& p, const CellIndices& own_pieces,
                                        ClusterMatch& m, const PosedModel& mine,
                                        const std::vector<PosedModel>& models,
                                        const MatchingParams& params) {
    const TemplateScore& s = m.scores[m.pick.template_index];
    const double up = view.projection.towardSensor();
    std::vector<CellIndex> crowded;
    crowdingCells(scene, view, p.outline(), s.T_world_part, params.clearance_cells,
                  params.cover_margin_mm, &crowded);
    std::vector<const PosedModel*> others;  // identified, not this part
    for (const PosedModel& o : models)
        if (&o != &mine && o.identified && !samePart(o, mine)) others.push_back(&o);
    m.crowding_cells =
        static_cast<int>(std::count_if(crowded.begin(), crowded.end(), [&](CellIndex i) {
            return !std::binary_search(own_pieces.begin(), own_pieces.end(), i) &&
                   std::none_of(others.begin(), others.end(), [&](const PosedModel* o) {
                       return holds(scene, *o, i, up, params.cover_margin_mm);
                   });
        }));
    if (m.crowding_cells > 0)
        return "may be covered: a surface no identified part's model holds is higher than its "
               "outline in " +
               std::to_string(m.crowding_cells) + " cells close to it";
    const int reach = params.crowding_model_reach_cells;
    const CellBox near = grownBox(mine, reach);
    for (const PosedModel& o : models) {
        if (!otherPartNear(o, mine, near)) continue;
        const int cells = modelNearOverCells(scene, mine.top, o.top, reach, params.cover_margin_mm);
        if (cells == 0) continue;
        return "may be covered: the model of the " + o.part +
               (o.identified ? " identified in " : " that may be in ") + whereOf(o) +
               " is higher than its model within " + std::to_string(reach) + " cell(s) of " +
               std::to_string(cells) + " of its cells";
    }
    return "";
}

std::string darkContactReason(const RangeMap& scene, const ClusterView& view,
                              const PreparedTemplate& p, ClusterMatch& m,
                              const MatchingParams& params) {
    const TemplateScore& s = m.scores[m.pick.template_index];
    const std::vector<Eigen::Vector3f>& outline = p.outline();
    m.dark_contact_cells =
        darkContactCells(scene, view, outline, s.T_world_part, params.clear_shadow_reach_cells,
                         params.cover_margin_mm);
    if (m.dark_contact_cells > 0)
        return "may be covered: " + std::to_string(m.dark_contact_cells) +
               " unseen cells of it lie in a shadow that reaches a higher surface";
    return "";
}

std::string clearReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                        ClusterMatch& m, const MatchingParams& params) {
    // unidentified: judged with every other pick's once all matches are
    // known (match.cpp: withholdCrowdedPicks).
    if (params.crowding_check != "unidentified") {
        const std::string crowded = crowdedReason(scene, view, p, m, params);
        if (!crowded.empty()) return crowded;
    }
    const TemplateScore& s = m.scores[m.pick.template_index];
    const double silhouette_unseen =
        100.0 * s.cover.silhouette_unseen_cells / std::max(1, s.cover.silhouette_cells);
    if (std::max(s.cover.percentOfFootprint(s.cover.unseen_cells), silhouette_unseen) >
        params.clear_max_unseen_percent)
        return "may be covered: too much of it unseen to overrule segmentation's occlusion";
    // A joined or reviewed match's shadows may be judged with every other
    // pick's, once all matches are known (match.cpp:
    // withholdInUnexplainedShadows).
    const std::string& shadows =
        m.reviewed < 0 ? params.joined_dark_contact : params.reviewed_dark_contact;
    if (shadows == "unidentified" && params.dark_contact_check == "unidentified") return "";
    return darkContactReason(scene, view, p, m, params);
}

}  // namespace pickcell
