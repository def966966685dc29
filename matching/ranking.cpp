#include "matching/ranking.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "matching/cover_check.h"

namespace pickcell {
namespace {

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
                                  "(the sensor saw through an aligned template, or the cluster "
                                  "goes on past its outline)"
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

// continuedCells as a share of the ring around the outline, %.
double continuedPercent(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                        const Eigen::Isometry3d& T_world_part, const MatchingParams& params) {
    int ring = 0;
    const int continued =
        continuedCells(scene, view, p.outline(), T_world_part, params.cover_margin_mm, &ring);
    return 100.0 * continued / std::max(1, ring);
}

}  // namespace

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
                                 params.cover_margin_mm, prepared[t].modelOutline());
            s.contradicted = s.cover.percentOfFootprint(s.cover.seen_through_cells) >
                             params.max_seen_through_percent;
        }
        m.scores.push_back(s);
    }
    rank(m, templates, params);
    // A winner whose cluster goes on past its outline is a fit to a piece of
    // something larger: contradicted, and the rest ranked again. Checked on
    // winners only (one test per cluster, mostly); a rival that would fail
    // it still counts in the ambiguity rule, as before the test.
    while (m.assigned && params.max_continued_percent < 100.0) {
        TemplateScore& w = m.scores[m.pick.template_index];
        w.continued_percent = continuedPercent(scene, view, prepared[w.template_index],
                                               w.T_world_part, params);
        if (w.continued_percent <= params.max_continued_percent) break;
        w.contradicted = true;
        m.assigned = false;
        m.pick.template_index = -1;
        rank(m, templates, params);
    }
    return m;
}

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

double candidateError(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                      const Alignment& a, const MatchingParams& params) {
    const DisparityMap& dm = a.disparity;
    if (!(a.usable && dm.ok && dm.overlap_percent >= p.min_overlap_percent &&
          dm.error_mm <= p.max_error_mm))
        return std::numeric_limits<double>::infinity();
    const CoverCheck c =
        checkCover(scene, view, p.points, a.T_world_part, params.cover_margin_mm, p.modelOutline());
    const bool candidate =
        c.percentOfFootprint(c.seen_through_cells) <= params.max_seen_through_percent &&
        (params.max_continued_percent >= 100.0 ||
         continuedPercent(scene, view, p, a.T_world_part, params) <= params.max_continued_percent);
    return candidate ? dm.error_mm : std::numeric_limits<double>::infinity();
}

}  // namespace pickcell
