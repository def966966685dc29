#include "matching/match.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/params.h"
#include "matching/align.h"
#include "matching/cluster_view.h"
#include "matching/cover_check.h"
#include "matching/piece_contacts.h"
#include "matching/pose.h"

namespace pickcell {
namespace {

// Two picks of one part kind whose templates' centres are closer than this
// are one part (fragments of it): no two real parts are that close.
constexpr double kSamePartMm = 3.0;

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

// True if a cell of `cells` lies within `margin` cells of the map's edge.
bool nearEdge(const RangeMap& scene, const CellIndices& cells, int margin) {
    if (margin <= 0) return false;
    for (CellIndex i : cells) {
        const int r = scene.rowOf(i), c = scene.colOf(i);
        if (r < margin || c < margin || r >= scene.rows() - margin || c >= scene.cols() - margin)
            return true;
    }
    return false;
}

// OF a template needs to be a candidate: its own threshold, else the default.
double overlapThreshold(const Template& t, const MatchingParams& params) {
    return t.min_overlap_percent.value_or(params.min_overlap_percent);
}

// Rest poses whose model "up" directions are closer than this are one face.
constexpr double kSameFaceRad = 5.0 * M_PI / 180.0;

// The sensor's "up" in a template's model frame: the face it was scanned on.
Eigen::Vector3d upInModel(const Template& t) {
    return t.T_template_model.linear().transpose() * Eigen::Vector3d::UnitZ();
}

// Two templates of one part scanned on one face (at other yaws, say).
bool sameFace(const Template& a, const Template& b) {
    return a.part == b.part && upInModel(a).dot(upInModel(b)) >= std::cos(kSameFaceRad);
}

// One decimal, for reasons.
std::string fixed1(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", x);
    return text;
}

// Selection rule of method.md §4 for one cluster, and three rules beyond it:
// a template whose aligned footprint the sensor saw through (cover_check.h)
// is no candidate, whatever its OF and EF; another part's candidate that
// explains clearly more (OF above the winner's by ambiguity_margin_percent)
// makes that part the winner; a winner another part's candidate nearly
// equals in OF is ambiguous.
void rank(ClusterMatch& m, const std::vector<Template>& templates, const MatchingParams& params) {
    for (TemplateScore& s : m.scores) {
        s.candidate = s.usable && !s.contradicted &&
                      s.overlap_percent >= overlapThreshold(templates[s.template_index], params);
    }
    // The lowest EF among the candidates `eligible` takes. EF at the noise
    // floor does not tell templates apart: any flat patch matches a flat top
    // with the noise's RMS. Among the candidates whose EF is within ef_tie_mm
    // of the lowest, the one that explains most of the union footprint
    // (highest OF) wins.
    auto lowestError = [&](auto&& eligible) {
        int b = -1;
        for (const TemplateScore& s : m.scores) {
            if (s.candidate && eligible(s) && (b < 0 || s.error_mm < m.scores[b].error_mm))
                b = s.template_index;
        }
        if (b >= 0 && params.ef_tie_mm > 0.0) {
            const double ef_best = m.scores[b].error_mm;
            for (const TemplateScore& s : m.scores) {
                if (s.candidate && eligible(s) && s.error_mm <= ef_best + params.ef_tie_mm &&
                    s.overlap_percent > m.scores[b].overlap_percent)
                    b = s.template_index;
            }
        }
        return b;
    };
    int best = lowestError([](const TemplateScore&) { return true; });
    // A candidate of another part, or of another face of the part, that
    // explains clearly more (by the ambiguity margin) is that part on that
    // face: the lower EF of a smaller template is a fit to the cluster's
    // simplest face (an L bracket's face on the side of a T part, OF 82-88
    // against the T's 99, EF 0.04 against the T's 0.07-0.24 from the few cells
    // at its walls; an L bracket lying flat on the base of one standing on an
    // arm, OF 87 against 94, 21 mm off). Of that face, the lowest EF.
    if (best >= 0 && params.ambiguity_margin_percent > 0.0) {
        const TemplateScore* most = &m.scores[best];
        for (const TemplateScore& s : m.scores) {
            if (s.candidate && s.overlap_percent > most->overlap_percent) most = &s;
        }
        const Template& face = templates[most->template_index];
        if (!sameFace(face, templates[best]) &&
            most->overlap_percent >
                m.scores[best].overlap_percent + params.ambiguity_margin_percent) {
            best = lowestError([&](const TemplateScore& s) {
                return sameFace(templates[s.template_index], face);
            });
        }
    }
    if (best < 0) {
        const bool contradicted =
            std::any_of(m.scores.begin(), m.scores.end(),
                        [](const TemplateScore& s) { return s.contradicted; });
        m.reason = contradicted ? "no template reaches the overlap threshold uncontradicted "
                                  "(the sensor saw through an aligned template)"
                                : "no template reaches the overlap threshold";
        return;
    }
    // A candidate of another part that explains nearly as much: which part
    // this is cannot be told, so none is claimed.
    if (params.ambiguity_margin_percent > 0.0) {
        const double of_best = m.scores[best].overlap_percent;
        for (const TemplateScore& s : m.scores) {
            if (!s.candidate || templates[s.template_index].part == templates[best].part ||
                s.overlap_percent < of_best - params.ambiguity_margin_percent)
                continue;
            m.reason = "ambiguous: " + templates[best].part + " (OF " + fixed1(of_best) + ") and " +
                       templates[s.template_index].part + " (OF " + fixed1(s.overlap_percent) +
                       ") both fit";
            return;
        }
    }
    const double max_ef = templates[best].max_error_mm.value_or(params.max_error_mm);
    if (m.scores[best].error_mm > max_ef) {
        m.reason = "best candidate's EF exceeds max_error_mm";
        return;
    }
    m.assigned = true;
    m.reason = "assigned";
    m.pick.template_index = best;
}

// The scores of every template on one cluster view, ranked.
ClusterMatch scoreView(const RangeMap& scene, const ClusterView& view, const Alignment* alignments,
                       const std::vector<PreparedTemplate>& prepared,
                       const std::vector<Template>& templates, const MatchingParams& params) {
    ClusterMatch m;
    if (!view.ok) {
        m.reason = "cluster too small or degenerate";
        return m;
    }
    for (int t = 0; t < static_cast<int>(templates.size()); ++t) {
        const Alignment& a = alignments[t];
        TemplateScore s;
        s.template_index = t;
        s.usable = a.usable && a.disparity.ok;
        s.converged = a.converged;
        s.iterations = a.iterations;
        s.overlap_percent = a.disparity.overlap_percent;
        s.error_mm = a.disparity.error_mm;
        s.T_world_part = a.T_world_part;
        s.message = a.message;
        if (s.usable && s.overlap_percent >= overlapThreshold(templates[t], params)) {
            s.cover = checkCover(scene, view, prepared[t].points, s.T_world_part,
                                 params.cover_margin_mm, prepared[t].silhouette);
            s.contradicted = s.cover.percentOfFootprint(s.cover.seen_through_cells) >
                             params.max_seen_through_percent;
        }
        m.scores.push_back(s);
    }
    rank(m, templates, params);
    return m;
}

// The aligned winner's top surfaces per footprint cell (templateTop): of
// its scanned points, and of its silhouette (empty if the template has none).
struct WinnerTop {
    FootprintTop scanned, silhouette;
};

WinnerTop winnerTop(const RangeMap& scene, const GridProjection& projection,
                    const PreparedTemplate& p, const Eigen::Isometry3d& T_world_part) {
    WinnerTop w;
    w.scanned = templateTop(scene, projection, p.points, T_world_part);
    if (!p.silhouette.empty())
        w.silhouette = templateTop(scene, projection, p.silhouette, T_world_part);
    return w;
}

// True if the aligned winner explains enough of `cells` (cover_check.h).
bool explains(const RangeMap& scene, const WinnerTop& top, double up, const CellIndices& cells,
              const MatchingParams& params) {
    return explainedPercent(scene, top.scanned, up, cells, params.cover_margin_mm,
                            top.silhouette.empty() ? nullptr : &top.silhouette) >=
           params.fragment_explained_percent;
}

// An unselected cluster, not one of `own_fragments`, that the aligned winner
// explains: a piece of the part that segmentation found under another
// cluster. -1 if none.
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

// The points the gates take for the part's whole top: its model silhouette
// if the template has one, else its scanned points.
const std::vector<Eigen::Vector3f>& outlineOf(const PreparedTemplate& p) {
    return p.silhouette.empty() ? p.points : p.silhouette;
}

// An identified part's aligned model, its top per cell (modelOverCells).
struct PosedModel {
    int cluster = -1;  // MatchResult::clusters index; -1: a reviewed unselected cluster
    std::string part;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    FootprintTop top;
    CellBox box;
};

PosedModel posedModel(const RangeMap& scene, const GridProjection& projection,
                      const PreparedTemplate& p, const std::string& part,
                      const Eigen::Isometry3d& T_world_part, int cluster) {
    PosedModel m;
    m.cluster = cluster;
    m.part = part;
    m.centre = T_world_part * p.centroid;
    m.top = templateTop(scene, projection, outlineOf(p), T_world_part);
    m.box = m.top.box();
    return m;
}

// Withholds every pick (a match neither covered nor otherwise withheld)
// under another part's posed model by more than max_covered_cells cells
// (MatchingParams::model_cover_check). A model of the same part within
// kSamePartMm is the part itself (another piece of it, aligned alike).
void withholdUnderModels(const std::vector<PosedModel>& models, std::vector<ClusterMatch>& clusters,
                         const MatchingParams& params) {
    for (const PosedModel& mine : models) {
        if (mine.cluster < 0) continue;
        ClusterMatch& m = clusters[static_cast<std::size_t>(mine.cluster)];
        if (!m.assigned || m.withheld()) continue;
        for (const PosedModel& other : models) {
            const bool same_part =
                other.part == mine.part && (other.centre - mine.centre).norm() < kSamePartMm;
            if (other.cluster == mine.cluster || same_part || !boxesOverlap(mine.box, other.box))
                continue;
            const int over = modelOverCells(mine.top, other.top, params.cover_margin_mm);
            if (over <= params.max_covered_cells) continue;
            m.covered = true;
            m.reason = "covered: the model of the " + other.part + " identified in " +
                       (other.cluster >= 0 ? "cluster " + std::to_string(other.cluster)
                                           : std::string("an unselected cluster")) +
                       " lies over " + std::to_string(over) + " of its cells";
            break;
        }
    }
}

// Why the winner's pose is not determined by the data, empty if it is:
// another template of its part scanned on the same face (made from the
// model, so the model frames are one, with the same model axis up: the
// face's scans at other yaws) fits as well (a candidate with EF within
// ef_tie_mm) and puts the model origin more than pose_consensus_mm from the
// winner's. The origin of a library part is its centre, which its
// symmetries keep, so right poses of a symmetric part agree too. Templates
// of different faces are not compared: two faces can look alike (a wedge's
// top and bottom are both sloped rectangles) while one of the poses lies
// partly below the plate.
std::string poseUncertainReason(const ClusterMatch& m, const std::vector<Template>& templates,
                                const MatchingParams& params) {
    const int w = m.pick.template_index;
    const Template& tw = templates[w];
    if (params.pose_consensus_mm <= 0.0 || tw.silhouette.empty()) return "";
    const TemplateScore& sw = m.scores[w];
    const Eigen::Vector3d origin = sw.T_world_part * tw.T_template_model.translation();
    for (const TemplateScore& s : m.scores) {
        const Template& t = templates[s.template_index];
        if (!s.candidate || s.template_index == w || t.silhouette.empty() || !sameFace(t, tw) ||
            s.error_mm > sw.error_mm + params.ef_tie_mm)
            continue;
        const double apart = (s.T_world_part * t.T_template_model.translation() - origin).norm();
        if (apart > params.pose_consensus_mm)
            return "pose uncertain: templates " + std::to_string(tw.id) + " and " +
                   std::to_string(t.id) + " fit alike " + fixed1(apart) + " mm apart";
    }
    return "";
}

// Why an identified part must not be picked (something lies or may lie over
// it), empty if nothing does.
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

// Why the aligned part may be covered although no cover test found a surface
// over it: another surface higher than its outline close to it (a neighbour
// over or pressed against a flank). Empty if none; sets m.crowding_cells.
std::string crowdedReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                          ClusterMatch& m, const MatchingParams& params) {
    const TemplateScore& s = m.scores[m.pick.template_index];
    const std::vector<Eigen::Vector3f>& outline = outlineOf(p);
    m.crowding_cells = crowdingCells(scene, view, outline, s.T_world_part, params.clearance_cells,
                                     params.cover_margin_mm);
    if (m.crowding_cells == 0) return "";
    return "may be covered: another surface is higher than its outline in " +
           std::to_string(m.crowding_cells) + " cells close to it";
}

// Why the aligned part may be covered in the dark: unseen cells of it in a
// shadow that reaches a higher surface (darkContactCells). Empty if none; sets
// m.dark_contact_cells.
std::string darkContactReason(const RangeMap& scene, const ClusterView& view,
                              const PreparedTemplate& p, ClusterMatch& m,
                              const MatchingParams& params) {
    const TemplateScore& s = m.scores[m.pick.template_index];
    const std::vector<Eigen::Vector3f>& outline = outlineOf(p);
    m.dark_contact_cells =
        darkContactCells(scene, view, outline, s.T_world_part, params.clear_shadow_reach_cells,
                         params.cover_margin_mm);
    if (m.dark_contact_cells > 0)
        return "may be covered: " + std::to_string(m.dark_contact_cells) +
               " unseen cells of it lie in a shadow that reaches a higher surface";
    return "";
}

// A match that overrules segmentation's occlusion judgment (a reviewed
// cluster, or fragments joined to their cluster) is picked only if the part
// is in the clear: not crowded, little of it unseen, and no shadow on it that
// reaches a higher surface. Empty if it is; sets m.crowding_cells and
// m.dark_contact_cells.
std::string clearReason(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                        ClusterMatch& m, const MatchingParams& params) {
    const std::string crowded = crowdedReason(scene, view, p, m, params);
    if (!crowded.empty()) return crowded;
    const TemplateScore& s = m.scores[m.pick.template_index];
    const double silhouette_unseen =
        100.0 * s.cover.silhouette_unseen_cells / std::max(1, s.cover.silhouette_cells);
    if (std::max(s.cover.percentOfFootprint(s.cover.unseen_cells), silhouette_unseen) >
        params.clear_max_unseen_percent)
        return "may be covered: too much of it unseen to overrule segmentation's occlusion";
    return darkContactReason(scene, view, p, m, params);
}

// Templates of one view by footprint area, closest to the cluster's first:
// the first is most often the part.
std::vector<int> byAreaGap(const ClusterView& view, const std::vector<PreparedTemplate>& prepared) {
    auto gap = [&](int t) {
        const double a = prepared[t].footprint_mm2, b = view.footprint_mm2;
        return a > 0 && b > 0 ? std::abs(std::log(a / b)) : std::numeric_limits<double>::max();
    };
    std::vector<int> order(prepared.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return gap(a) < gap(b); });
    return order;
}

// EF of the aligned pair if it is a candidate the sensor did not see through
// (the rules of rank()), else +inf.
double candidateError(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                      const Alignment& a, const MatchingParams& params) {
    const DisparityMap& dm = a.disparity;
    if (!(a.usable && dm.ok && dm.overlap_percent >= p.min_overlap_percent &&
          dm.error_mm <= p.max_error_mm))
        return std::numeric_limits<double>::infinity();
    const CoverCheck c =
        checkCover(scene, view, p.points, a.T_world_part, params.cover_margin_mm, p.silhouette);
    return c.percentOfFootprint(c.seen_through_cells) <= params.max_seen_through_percent
               ? dm.error_mm
               : std::numeric_limits<double>::infinity();
}

}  // namespace

MatchResult matchClusters(const RangeMap& scene, const std::vector<CellIndices>& clusters,
                          const std::vector<Template>& templates, const MatchingParams& params,
                          const UnselectedClusters& unselected) {
    MatchResult out;
    const auto start = std::chrono::steady_clock::now();
    if (!isValid(params, &out.message)) return out;
    const int nt = static_cast<int>(templates.size()), nc = static_cast<int>(clusters.size());
    // Views: the clusters, then each cluster with fragments joined to them.
    std::vector<std::vector<int>> fragments_of = unselected.fragments_of;  // indices into cells
    fragments_of.resize(nc);
    // Per cluster, its unions to try in order: with the shared fragments too
    // (unselected clusters under it and under others: a knob's foot that a
    // neighbour beside it also seems to cover), then with its own fragments
    // only. union_pieces: each union's unselected clusters.
    std::vector<std::vector<int>> shared_of = unselected.shared_fragments_of;
    shared_of.resize(nc);
    std::vector<CellIndices> unions;
    std::vector<std::vector<int>> union_pieces;
    std::vector<std::vector<int>> union_views(nc);
    auto addUnion = [&](int c, std::vector<int> pieces) {
        std::vector<const CellIndices*> cells = {&clusters[c]};
        for (int f : pieces) cells.push_back(&unselected.cells[f]);
        union_views[c].push_back(nc + static_cast<int>(unions.size()));
        unions.push_back(cellUnion(cells));
        union_pieces.push_back(std::move(pieces));
    };
    for (int c = 0; params.join_fragments && c < nc; ++c) {
        if (!shared_of[c].empty()) {
            std::vector<int> all = fragments_of[c];
            all.insert(all.end(), shared_of[c].begin(), shared_of[c].end());
            addUnion(c, std::move(all));
        }
        if (!fragments_of[c].empty()) addUnion(c, fragments_of[c]);
    }
    std::vector<CellBox> unselected_box;
    for (const CellIndices& cells : unselected.cells)
        unselected_box.push_back(boundingBox(scene, cells));
    // Then, under review_occluded, every unselected cluster on its own.
    const int nu = static_cast<int>(unions.size());
    const int nr = params.review_occluded ? static_cast<int>(unselected.cells.size()) : 0;
    const int nv = nc + nu + nr;
    // Last (join_neighbours), the unions of unidentified touching pieces.
    std::vector<CellIndices> neighbour_unions;
    auto cellsOf = [&](int v) -> const CellIndices& {
        return v < nc        ? clusters[v]
               : v < nc + nu ? unions[v - nc]
               : v < nv      ? unselected.cells[v - nc - nu]
                             : neighbour_unions[v - nv];
    };
    std::vector<PreparedTemplate> prepared(nt);
    std::vector<ClusterView> views(nv);
    std::vector<Alignment> pairs(static_cast<std::size_t>(nt) * nv);

    std::vector<int> own_crowding(nr, 0);
    auto skipped = [&](int v) { return v >= nc + nu && v < nv && own_crowding[v - nc - nu] > 0; };

    tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(0, nt + nv, [&](int i) {
            if (i < nt) {
                prepared[i] = prepareTemplate(templates[i], params);
            } else {
                views[i - nt] = makeClusterView(scene, cellsOf(i - nt), params);
            }
        });
        // A reviewed cluster whose own cells are crowded is crowded under any
        // pose that covers them (the aligned outline holds them at their
        // heights): it is not aligned at all.
        tbb::parallel_for(0, nr, [&](int h) {
            const ClusterView& view = views[nc + nu + h];
            if (!view.ok) return;
            std::vector<Eigen::Vector3f> own;
            own.reserve(view.count);
            for (const Eigen::Vector3f& p : view.points)
                if (!std::isnan(p.z())) own.push_back(p);
            own_crowding[h] = crowdingCells(scene, view, own, Eigen::Isometry3d::Identity(),
                                            params.clearance_cells, params.cover_margin_mm);
        });
    });
    // Every template on views [v0, v1).
    auto alignViews = [&](int v0, int v1) {
        // Without the check there is no bound to use: every pair at once.
        if (params.fine_check_ef_margin_mm <= 0.0 || params.fine_check_round <= 0 || nt < 2) {
            tbb::parallel_for(v0 * nt, v1 * nt, [&](int i) {
                if (!skipped(i / nt))
                    pairs[i] = alignTemplate(prepared[i % nt], views[i / nt], params);
            });
            return;
        }
        // Per view, the closest-area template first; its EF, if a candidate,
        // bounds the fine checks of the view's other templates, which then run
        // in parallel (nested: idle workers take them from other views, no
        // barrier). The bound depends on the view's first pair only, so the
        // result does not depend on the thread count.
        tbb::parallel_for(v0, v1, [&](int v) {
            if (skipped(v)) return;
            const std::vector<int> order = byAreaGap(views[v], prepared);
            Alignment* row = &pairs[static_cast<std::size_t>(v) * nt];
            const int first = order[0];
            row[first] = alignTemplate(prepared[first], views[v], params);
            const double bound =
                candidateError(scene, views[v], prepared[first], row[first], params) +
                params.ef_tie_mm + params.fine_check_ef_margin_mm;
            tbb::parallel_for(1, nt, [&](int k) {
                row[order[k]] = alignTemplate(prepared[order[k]], views[v], params, bound);
            });
        });
    };
    arena.execute([&] { alignViews(0, nv); });

    // Each cluster's decision (its view, winner, cover and edge tests) on the
    // pool; then, in cluster order, one pick per part.
    out.clusters.resize(nc);
    std::vector<int> chosen_view(nc);
    // The gates of an identified match m of view v: its hidden piece, cover
    // and edge, and the clear rule if m overrules segmentation, else the
    // crowding and dark-contact checks if set to all. Sets covered,
    // pose_uncertain and reason.
    auto gate = [&](ClusterMatch& m, int v, bool overrules) {
        const int t = m.pick.template_index;
        m.reason = "assigned";
        m.pose_uncertain = false;
        std::string reason = coverReason(m.scores[t].cover, m.hidden_piece, params);
        if (reason.empty() && overrules)
            reason = clearReason(scene, views[v], prepared[t], m, params);
        if (reason.empty() && !overrules && params.crowding_check == "all")
            reason = crowdedReason(scene, views[v], prepared[t], m, params);
        if (reason.empty() && !overrules && params.dark_contact_check == "all")
            reason = darkContactReason(scene, views[v], prepared[t], m, params);
        m.covered = !reason.empty();
        if (m.covered) {
            m.reason = reason;
        } else if (m.at_edge) {
            m.reason = "at the edge of the scan: the part may be cut";
        } else if (std::string why = poseUncertainReason(m, templates, params); !why.empty()) {
            m.pose_uncertain = true;
            m.reason = std::move(why);
        }
    };
    // An identified match's pick and disparity, its hidden piece other than
    // own_pieces (from its winner's top surface `top`), its edge test, then
    // the gates. own_pieces is kept for the own lower pieces below.
    std::vector<std::vector<int>> judged_own(nc);
    auto judge = [&](ClusterMatch& m, int v, int cluster, const WinnerTop& top, double up,
                     const std::vector<int>& own_pieces, bool overrules) {
        if (cluster >= 0) judged_own[cluster] = own_pieces;
        const int t = m.pick.template_index;
        m.hidden_piece =
            hiddenPiece(scene, top, up, unselected, unselected_box, own_pieces, params);
        m.pick = makePick(cluster, t, templates[t], m.scores[t], views[v]);
        m.pick.covered_cells = m.scores[t].cover.covered_cells;
        m.disparity = std::move(pairs[static_cast<std::size_t>(v) * nt + t].disparity);
        m.at_edge = nearEdge(scene, cellsOf(v), params.edge_margin_cells);
        gate(m, v, overrules);
    };
    // The winner's top surface per footprint cell, for the piece tests.
    auto topOf = [&](const ClusterMatch& w, int view) {
        const int t = w.pick.template_index;
        return winnerTop(scene, views[view].projection, prepared[t], w.scores[t].T_world_part);
    };
    auto decide = [&](int c) {
        ClusterMatch& m = out.clusters[c];
        int v = c;
        const double up = views[c].projection.towardSensor();
        WinnerTop top;
        const std::vector<int>* own_pieces = &fragments_of[c];
        for (int u : union_views[c]) {
            ClusterMatch joined =
                scoreView(scene, views[u], &pairs[static_cast<std::size_t>(u) * nt], prepared,
                          templates, params);
            if (!joined.assigned) continue;
            WinnerTop joined_top = topOf(joined, u);
            const std::vector<int>& pieces = union_pieces[u - nc];
            auto piece = [&](int f) {
                return explains(scene, joined_top, up, unselected.cells[f], params);
            };
            // One part only if the union's winner explains each piece on its
            // own: a part lying on another is never explained by either's
            // template over both.
            if (!explains(scene, joined_top, up, clusters[c], params) ||
                !std::all_of(pieces.begin(), pieces.end(), piece))
                continue;
            m = std::move(joined);
            m.joined_fragments = true;
            // The shared pieces joined beyond segmentation's fragments.
            m.joined_unselected.assign(pieces.begin() + fragments_of[c].size(), pieces.end());
            top = std::move(joined_top);
            own_pieces = &pieces;
            v = u;
            break;
        }
        if (v == c) {
            m = scoreView(scene, views[c], &pairs[static_cast<std::size_t>(c) * nt], prepared,
                          templates, params);
            if (m.assigned) top = topOf(m, c);
        }
        chosen_view[c] = v;
        if (m.assigned) judge(m, v, c, top, up, *own_pieces, m.joined_fragments);
    };
    // A reviewed cluster is picked only if its winner passes every test
    // above and is in the clear (clearReason).
    std::vector<ClusterMatch> reviewed(nr);
    auto review = [&](int h) {
        const int v = nc + nu + h;
        ClusterMatch& m = reviewed[h];
        if (own_crowding[h] > 0) {
            m.reviewed = h;
            m.crowding_cells = own_crowding[h];
            m.reason = "not reviewed: another surface is higher than its own cells close to them";
            return;
        }
        m = scoreView(scene, views[v], &pairs[static_cast<std::size_t>(v) * nt], prepared,
                      templates, params);
        m.reviewed = h;
        if (!m.assigned) return;
        const int t = m.pick.template_index;
        // Its own fragments (under it only) are pieces of it, not hidden ones.
        std::vector<int> own = {h};
        if (static_cast<std::size_t>(h) < unselected.unselected_fragments_of.size()) {
            const std::vector<int>& f = unselected.unselected_fragments_of[h];
            own.insert(own.end(), f.begin(), f.end());
        }
        judge(m, v, -1,
              winnerTop(scene, views[v].projection, prepared[t], m.scores[t].T_world_part),
              views[v].projection.towardSensor(), own, true);
        if (!m.withheld())
            m.reason = "assigned (judged occluded by segmentation, found in the clear)";
    };
    arena.execute([&] {
        tbb::parallel_for(0, nc, decide);
        tbb::parallel_for(0, nr, review);
    });
    if (params.join_neighbours) {
        // Unidentified pieces of one part in no occlusion relation: each
        // unidentified selected cluster with the unidentified clusters it
        // touches (pieceUnions). Piece ids: k < nc the selected cluster k,
        // nc + h the unselected cluster h. Unidentified: a selected cluster
        // without a winner, or whose winner is covered (by the piece beside
        // it, it may be: an L bracket's base alone fits the bracket lying
        // flat, 21 mm off, and its standing arm's top covers that), an
        // unselected one that no match holds (as a fragment or hidden piece)
        // and no review identified. A union replaces a match only if its
        // winner explains every piece.
        std::vector<uint8_t> open(static_cast<std::size_t>(nc) + unselected.cells.size(), 1);
        for (int c = 0; c < nc; ++c) {
            const ClusterMatch& m = out.clusters[c];
            open[c] = (!m.assigned || m.covered) && views[c].ok;
            if (m.hidden_piece >= 0) open[nc + m.hidden_piece] = 0;
            if (m.joined_fragments)
                for (int f : fragments_of[c]) open[nc + f] = 0;
            for (int h : m.joined_unselected) open[nc + h] = 0;
        }
        for (int h = 0; h < nr; ++h) open[nc + h] = open[nc + h] && !reviewed[h].assigned;
        const std::vector<uint8_t> want(open.begin(), open.begin() + nc);
        std::vector<PieceUnion> joins = pieceUnions(
            touchingPieces(scene, clusters, unselected.cells, want, params.neighbour_gap_cells),
            open);
        auto pieceCells = [&](int id) -> const CellIndices& {
            return id < nc ? clusters[id] : unselected.cells[id - nc];
        };
        // A union no template can overlap enough by area alone is no part.
        auto sized = [&](const PieceUnion& j) {
            const GridProjection& g = views[j.anchor].projection;
            std::size_t n = clusters[j.anchor].size();
            for (int id : j.pieces) n += pieceCells(id).size();
            const double area = g.pinhole ? 0.0 : n * g.dx_mm * g.dy_mm;
            return std::any_of(prepared.begin(), prepared.end(), [&](const PreparedTemplate& p) {
                return areasAllowOverlap(p, area);
            });
        };
        joins.erase(std::remove_if(joins.begin(), joins.end(),
                                   [&](const PieceUnion& j) { return !sized(j); }),
                    joins.end());
        for (const PieceUnion& j : joins) {
            std::vector<const CellIndices*> cells = {&clusters[j.anchor]};
            for (int id : j.pieces) cells.push_back(&pieceCells(id));
            neighbour_unions.push_back(cellUnion(cells));
        }
        const int nj = static_cast<int>(joins.size());
        views.resize(nv + nj);
        pairs.resize(static_cast<std::size_t>(nt) * (nv + nj));
        std::vector<ClusterMatch> joined(nj);
        std::vector<WinnerTop> joined_top(nj);
        std::vector<uint8_t> every(nj, 0);  // the winner explains every piece
        arena.execute([&] {
            tbb::parallel_for(
                nv, nv + nj, [&](int v) { views[v] = makeClusterView(scene, cellsOf(v), params); });
            alignViews(nv, nv + nj);
            tbb::parallel_for(0, nj, [&](int j) {
                const int v = nv + j;
                joined[j] = scoreView(scene, views[v], &pairs[static_cast<std::size_t>(v) * nt],
                                      prepared, templates, params);
                if (!joined[j].assigned) return;
                joined_top[j] = topOf(joined[j], v);
                const double up = views[v].projection.towardSensor();
                every[j] = explains(scene, joined_top[j], up, clusters[joins[j].anchor], params) &&
                           std::all_of(joins[j].pieces.begin(), joins[j].pieces.end(), [&](int id) {
                               return explains(scene, joined_top[j], up, pieceCells(id), params);
                           });
            });
        });
        // Per anchor in order, its union of most pieces, then lowest EF; each
        // piece joins one part.
        std::vector<int> order(nj);
        std::iota(order.begin(), order.end(), 0);
        auto ef = [&](int j) { return joined[j].scores[joined[j].pick.template_index].error_mm; };
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
            if (joins[a].anchor != joins[b].anchor) return joins[a].anchor < joins[b].anchor;
            if (every[a] != every[b]) return every[a] > every[b];
            if (joins[a].pieces.size() != joins[b].pieces.size())
                return joins[a].pieces.size() > joins[b].pieces.size();
            return every[a] && ef(a) < ef(b);
        });
        // The selected cluster s is a piece of the part matched with cluster c.
        auto takePiece = [&](int c, int s) {
            out.clusters[c].joined_clusters.push_back(s);
            out.clusters[s].piece_of = c;
            out.clusters[s].reason =
                "a piece of the part matched with cluster " + std::to_string(c);
        };
        std::vector<uint8_t> used(static_cast<std::size_t>(nc) + unselected.cells.size(), 0);
        for (int j : order) {
            const int c = joins[j].anchor;
            const std::vector<int>& pieces = joins[j].pieces;
            if (!every[j] || used[c] ||
                std::any_of(pieces.begin(), pieces.end(), [&](int id) { return used[id]; }))
                continue;
            used[c] = 1;
            ClusterMatch& m = out.clusters[c];
            m = std::move(joined[j]);
            m.joined_neighbours = true;
            std::vector<int> own;
            for (int id : pieces) {
                used[id] = 1;
                if (id < nc) {
                    takePiece(c, id);
                } else {
                    m.joined_unselected.push_back(id - nc);
                    own.push_back(id - nc);
                }
            }
            chosen_view[c] = nv + j;
            judge(m, nv + j, c, joined_top[j], views[nv + j].projection.towardSensor(), own, true);
        }
        // Last, an unidentified cluster that an identified match's winner
        // explains is a piece of that part.
        std::vector<WinnerTop> tops(nc);
        std::vector<uint8_t> have_top(nc, 0);
        for (int s = 0; s < nc; ++s) {
            if (out.clusters[s].assigned || out.clusters[s].piece_of >= 0) continue;
            for (int c = 0; c < nc; ++c) {
                ClusterMatch& m = out.clusters[c];
                if (c == s || !m.assigned) continue;
                if (!have_top[c]) {
                    tops[c] = topOf(m, chosen_view[c]);
                    have_top[c] = 1;
                }
                const double up = views[chosen_view[c]].projection.towardSensor();
                if (!explains(scene, tops[c], up, clusters[s], params)) continue;
                takePiece(c, s);
                break;
            }
        }
    }
    // A hidden piece under nothing but the match's own clusters (a knob on
    // its side: segmentation split the head in two selected clusters, and the
    // foot beside it lies under both) is the part's own lower piece, not one
    // under another part: it joins the match, which then overrules
    // segmentation's judgment of that piece and must be in the clear. Its
    // gates run again on the view of all its pieces, so that none of them is
    // taken for a surface over or beside the part.
    auto ownLowerPiece = [&](int c, int h) {
        const std::size_t k = static_cast<std::size_t>(h);
        if (k >= unselected.over_selected.size() || k >= unselected.over_unselected.size())
            return false;
        const std::vector<int>& over = unselected.over_selected[k];
        const std::vector<int>& own = out.clusters[c].joined_clusters;
        return !over.empty() && unselected.over_unselected[k].empty() &&
               std::all_of(over.begin(), over.end(), [&](int s) {
                   return s == c || std::find(own.begin(), own.end(), s) != own.end();
               });
    };
    // A hidden piece under other clusters too is still the part's (its
    // winner explains it) unless another match holds it as well: it joins
    // the match, so that the part is one cluster, and the match stays
    // covered by it (the piece may lie under another part).
    std::vector<int> holders(unselected.cells.size(), 0);  // matches holding each piece
    for (int c = 0; c < nc; ++c) {
        const ClusterMatch& m = out.clusters[c];
        if (m.hidden_piece >= 0) ++holders[m.hidden_piece];
        if (m.joined_fragments)
            for (int f : fragments_of[c]) ++holders[f];
        for (int h : m.joined_unselected) ++holders[h];
    }
    const int aligned_views = static_cast<int>(views.size());
    for (int c = 0; c < nc; ++c) {
        ClusterMatch& m = out.clusters[c];
        const int first_hidden = m.hidden_piece;
        auto joinable = [&](int h) {
            return ownLowerPiece(c, h) || holders[h] == (h == first_hidden ? 1 : 0);
        };
        if (!m.assigned || m.hidden_piece < 0 || !joinable(m.hidden_piece)) continue;
        const int v = chosen_view[c];
        const WinnerTop top = topOf(m, v);
        const double up = views[v].projection.towardSensor();
        int under_another = -1;  // the first joined piece under another part's cluster
        while (m.hidden_piece >= 0 && joinable(m.hidden_piece)) {
            if (under_another < 0 && !ownLowerPiece(c, m.hidden_piece))
                under_another = m.hidden_piece;
            judged_own[c].push_back(m.hidden_piece);
            m.joined_unselected.push_back(m.hidden_piece);
            m.hidden_piece =
                hiddenPiece(scene, top, up, unselected, unselected_box, judged_own[c], params);
        }
        if (m.hidden_piece < 0) m.hidden_piece = under_another;
        std::vector<const CellIndices*> pieces = {&cellsOf(v)};
        for (int s : m.joined_clusters) pieces.push_back(&clusters[s]);
        for (int h : judged_own[c]) pieces.push_back(&unselected.cells[h]);
        const CellIndices whole = cellUnion(pieces);
        views.push_back(makeClusterView(scene, whole, params));
        chosen_view[c] = static_cast<int>(views.size()) - 1;
        m.at_edge = nearEdge(scene, whole, params.edge_margin_cells);
        const int t = m.pick.template_index;
        TemplateScore& w = m.scores[t];
        w.cover = checkCover(scene, views.back(), prepared[t].points, w.T_world_part,
                             params.cover_margin_mm, prepared[t].silhouette);
        m.pick.covered_cells = w.cover.covered_cells;
        gate(m, chosen_view[c], true);
    }
    // A reviewed cluster that a selected match took as a fragment or found to
    // be a hidden piece of its part is that part's, not one of its own.
    std::vector<bool> taken(nr, false);
    out.review_outcomes.resize(nr);
    for (int c = 0; c < nc && nr > 0; ++c) {
        const ClusterMatch& m = out.clusters[c];
        if (m.hidden_piece >= 0) taken[m.hidden_piece] = true;
        if (m.joined_fragments)
            for (int f : fragments_of[c]) taken[f] = true;
        for (int h : m.joined_unselected) taken[h] = true;
    }
    for (int h = 0; h < nr; ++h) {
        ClusterMatch& m = reviewed[h];
        out.review_outcomes[h] = taken[h] ? "a piece of a selected cluster's part"
                                 : m.assigned
                                     ? m.pick.part + " (OF " +
                                           std::to_string(std::lround(m.pick.overlap_percent)) +
                                           "): " + m.reason
                                     : m.reason;
        if (taken[h] || !m.assigned || m.withheld()) continue;
        m.pick.cluster = static_cast<int>(out.clusters.size());
        chosen_view.push_back(nc + nu + h);
        out.clusters.push_back(std::move(m));
    }
    if (params.model_cover_check) {
        // Every identified part's aligned model: the matches, the reviews
        // that were neither picked nor taken, and each candidate of a
        // cluster left unidentified with candidates (ambiguous, or EF too
        // high: it may hold any of them).
        struct Job {
            const ClusterMatch* match;
            int cluster, view, t;
        };
        std::vector<Job> jobs;
        for (int c = 0; c < static_cast<int>(out.clusters.size()); ++c) {
            const ClusterMatch& m = out.clusters[c];
            if (m.assigned) {
                jobs.push_back({&m, c, chosen_view[c], m.pick.template_index});
            } else if (m.piece_of < 0 && c < nc) {
                for (const TemplateScore& s : m.scores)
                    if (s.candidate) jobs.push_back({&m, c, chosen_view[c], s.template_index});
            }
        }
        for (int h = 0; h < nr; ++h)
            if (!taken[h] && reviewed[h].assigned && reviewed[h].withheld())
                jobs.push_back({&reviewed[h], -1, nc + nu + h, reviewed[h].pick.template_index});
        std::vector<PosedModel> models(jobs.size());
        arena.execute([&] {
            tbb::parallel_for(0, static_cast<int>(jobs.size()), [&](int j) {
                const Job& job = jobs[j];
                models[j] = posedModel(scene, views[job.view].projection, prepared[job.t],
                                       templates[job.t].part, job.match->scores[job.t].T_world_part,
                                       job.cluster);
            });
        });
        withholdUnderModels(models, out.clusters, params);
    }
    if (params.dark_contact_check == "unidentified") {
        // The cells of every identified part (its clusters and the pieces it
        // took). A shadow on a pick that reaches a higher surface none of
        // them holds may hide the overhang of a part no match identified
        // (seed 74: a T part the statistical filter removed whole lies over
        // an L bracket's edge in the bracket's shadow).
        std::vector<uint8_t> identified(scene.size(), 0);
        auto mark = [&](const CellIndices& cells) {
            for (CellIndex i : cells) identified[static_cast<std::size_t>(i)] = 1;
        };
        for (int c = 0; c < static_cast<int>(out.clusters.size()); ++c) {
            const ClusterMatch& m = out.clusters[c];
            if (!m.assigned) continue;
            if (c < nc) mark(clusters[c]);
            if (m.reviewed >= 0) mark(unselected.cells[m.reviewed]);
            for (int k : m.joined_clusters) mark(clusters[k]);
            for (int h : m.joined_unselected) mark(unselected.cells[h]);
            if (m.joined_fragments && c < nc)
                for (int f : fragments_of[c]) mark(unselected.cells[f]);
        }
        arena.execute([&] {
            tbb::parallel_for(0, static_cast<int>(out.clusters.size()), [&](int c) {
                ClusterMatch& m = out.clusters[c];
                if (!m.assigned || m.withheld()) return;
                const int t = m.pick.template_index;
                const int dark = darkContactCells(
                    scene, views[chosen_view[c]], outlineOf(prepared[t]), m.scores[t].T_world_part,
                    params.clear_shadow_reach_cells, params.cover_margin_mm, &identified);
                if (dark == 0) return;
                m.covered = true;
                m.dark_contact_cells = dark;
                m.reason = "may be covered: " + std::to_string(dark) +
                           " unseen cells of it lie in a shadow that reaches a surface no "
                           "identified part holds";
            });
        });
    }

    for (int c = 0; c < static_cast<int>(out.clusters.size()); ++c) {
        ClusterMatch& m = out.clusters[c];
        if (!m.assigned || m.withheld()) continue;
        const int v = chosen_view[c], t = m.pick.template_index;
        // Fragments of one part split by segmentation align to the same pose:
        // one pick per part, from its largest fragment.
        const Eigen::Vector3d centre = m.pick.T_world_part * prepared[t].centroid;
        auto same = std::find_if(out.picks.begin(), out.picks.end(), [&](const Pick& q) {
            return q.part == m.pick.part &&
                   (q.T_world_part * prepared[q.template_index].centroid - centre).norm() <
                       kSamePartMm;
        });
        if (same == out.picks.end()) {
            out.picks.push_back(m.pick);
            continue;
        }
        ClusterMatch& other = out.clusters[same->cluster];
        if (views[v].count > views[chosen_view[same->cluster]].count) {
            other.same_part_as = c;
            other.reason = "the same part as cluster " + std::to_string(c);
            *same = m.pick;
        } else {
            m.same_part_as = same->cluster;
            m.reason = "the same part as cluster " + std::to_string(same->cluster);
        }
    }
    const bool by_height = params.pick_order == "highest";
    std::stable_sort(out.picks.begin(), out.picks.end(), [&](const Pick& a, const Pick& b) {
        return by_height ? a.top_z_mm > b.top_z_mm : a.error_mm < b.error_mm;
    });
    out.alignments = nt * (aligned_views -
                           static_cast<int>(std::count_if(own_crowding.begin(), own_crowding.end(),
                                                          [](int n) { return n > 0; })));
    out.ok = true;
    out.message =
        std::to_string(out.picks.size()) + " of " + std::to_string(nc) + " clusters assigned";
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace pickcell
