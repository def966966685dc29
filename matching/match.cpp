#include "matching/match.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "core/params.h"
#include "matching/align.h"
#include "matching/cluster_view.h"
#include "matching/cover_check.h"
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

// Selection rule of method.md §4 for one cluster, and one rule beyond it: a
// template whose aligned footprint the sensor saw through (cover_check.h) is
// no candidate, whatever its OF and EF.
void rank(ClusterMatch& m, const std::vector<Template>& templates, const MatchingParams& params) {
    int best = -1;
    for (TemplateScore& s : m.scores) {
        s.candidate = s.usable && !s.contradicted &&
                      s.overlap_percent >= overlapThreshold(templates[s.template_index], params);
        if (s.candidate && (best < 0 || s.error_mm < m.scores[best].error_mm)) {
            best = s.template_index;
        }
    }
    // EF at the noise floor does not tell templates apart: any flat patch
    // matches a flat top with the noise's RMS. Among the candidates whose EF
    // is within ef_tie_mm of the lowest, the one that explains most of the
    // union footprint (highest OF) wins.
    if (best >= 0 && params.ef_tie_mm > 0.0) {
        const double ef_best = m.scores[best].error_mm;
        for (const TemplateScore& s : m.scores) {
            if (s.candidate && s.error_mm <= ef_best + params.ef_tie_mm &&
                s.overlap_percent > m.scores[best].overlap_percent)
                best = s.template_index;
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
    const double max_ef = templates[best].max_error_mm.value_or(params.max_error_mm);
    if (m.scores[best].error_mm > max_ef) {
        m.reason = "best candidate's EF exceeds max_error_mm";
        return;
    }
    m.assigned = true;
    m.reason = "assigned";
    m.pick.template_index = best;
}

}  // namespace

MatchResult matchClusters(const RangeMap& scene, const std::vector<CellIndices>& clusters,
                          const std::vector<Template>& templates, const MatchingParams& params) {
    MatchResult out;
    const auto start = std::chrono::steady_clock::now();
    if (!isValid(params, &out.message)) return out;
    const int nt = static_cast<int>(templates.size()), nc = static_cast<int>(clusters.size());
    std::vector<PreparedTemplate> prepared(nt);
    std::vector<ClusterView> views(nc);
    std::vector<Alignment> pairs(static_cast<std::size_t>(nt) * nc);

    tbb::task_arena arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(0, nt + nc, [&](int i) {
            if (i < nt) {
                prepared[i] = prepareTemplate(templates[i], params);
            } else {
                views[i - nt] = makeClusterView(scene, clusters[i - nt], params);
            }
        });
        tbb::parallel_for(0, nt * nc, [&](int i) {
            pairs[i] = alignTemplate(prepared[i % nt], views[i / nt], params);
        });
    });

    out.clusters.resize(nc);
    for (int c = 0; c < nc; ++c) {
        ClusterMatch& m = out.clusters[c];
        if (!views[c].ok) {
            m.reason = "cluster too small or degenerate";
            continue;
        }
        for (int t = 0; t < nt; ++t) {
            const Alignment& a = pairs[static_cast<std::size_t>(c) * nt + t];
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
                s.cover = checkCover(scene, views[c], prepared[t].points, s.T_world_part,
                                     params.cover_margin_mm);
                s.contradicted = s.cover.percentOfFootprint(s.cover.seen_through_cells) >
                                 params.max_seen_through_percent;
            }
            m.scores.push_back(s);
        }
        rank(m, templates, params);
        if (!m.assigned) continue;
        const int t = m.pick.template_index;
        m.pick = makePick(c, t, templates[t], m.scores[t], views[c]);
        const CoverCheck& cover = m.scores[t].cover;
        m.pick.covered_cells = cover.covered_cells;
        const bool covered = cover.covered_cells > params.max_covered_cells;
        m.covered =
            covered || cover.percentOfFootprint(cover.unseen_cells) > params.max_unseen_percent;
        m.disparity = std::move(pairs[static_cast<std::size_t>(c) * nt + t].disparity);
        m.at_edge = nearEdge(scene, clusters[c], params.edge_margin_cells);
        if (m.covered) {
            m.reason = covered ? "covered: another surface lies over " +
                                     std::to_string(cover.covered_cells) + " of its " +
                                     std::to_string(cover.footprint_cells) + " cells"
                               : "may be covered: the sensor saw nothing in " +
                                     std::to_string(cover.unseen_cells) + " of its " +
                                     std::to_string(cover.footprint_cells) + " cells";
            continue;
        }
        if (m.at_edge) {
            m.reason = "at the edge of the scan: the part may be cut";
            continue;
        }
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
        if (views[c].count > views[same->cluster].count) {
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
    out.alignments = nt * nc;
    out.ok = true;
    out.message =
        std::to_string(out.picks.size()) + " of " + std::to_string(nc) + " clusters assigned";
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace pickcell
