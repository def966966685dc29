#include "matching/match.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

#include "core/params.h"
#include "matching/align.h"
#include "matching/cluster_view.h"
#include "matching/cover_check.h"
#include "matching/gates.h"
#include "matching/piece_contacts.h"
#include "matching/ranking.h"

namespace pickcell {
namespace {

// A review's outcome for the log when it identified a part.
std::string identifiedOutcome(const ClusterMatch& m) {
    return m.pick.part + " (OF " + std::to_string(std::lround(m.pick.overlap_percent)) +
           "): " + m.reason;
}

// One matchClusters call: its inputs, its working state, and its phases in
// the order run() calls them. The views (one per cell set that templates are
// aligned to) are indexed
//   [0, nc)          the clusters given,
//   [nc, nc+nu)      each cluster with fragments joined to it,
//   [nc+nu, nv)      the unselected clusters (review_occluded),
//   [nv, ...)        the unions of touching pieces (join_neighbours), then
//                    the whole views of matches that took hidden pieces.
// pairs_[v * nt + t] is template t aligned to view v.
class ClusterMatcher {
  public:
    ClusterMatcher(const RangeMap& scene, const std::vector<CellIndices>& clusters,
                   const std::vector<Template>& templates, const MatchingParams& params,
                   const UnselectedClusters& unselected, MatchResult& out)
        : scene_(scene),
          clusters_(clusters),
          templates_(templates),
          params_(params),
          unselected_(unselected),
          out_(out),
          nt_(static_cast<int>(templates.size())),
          nc_(static_cast<int>(clusters.size())),
          arena_(params.threads > 0 ? params.threads : tbb::task_arena::automatic) {}

    void run() {
        planViews();
        prepareViews();
        arena_.execute([&] { alignViews(0, nv_); });
        decideAll();
        if (params_.join_neighbours) joinNeighbours();
        joinHiddenPieces();
        appendReviews();
        const bool crowding_by_models = params_.crowding_check == "unidentified";
        if (params_.model_cover_check || crowding_by_models) poseModels();
        if (params_.model_cover_check) withholdUnderModels(scene_, models_, out_.clusters, params_);
        if (crowding_by_models) withholdCrowdedPicks();
        if (params_.dark_contact_check == "unidentified") withholdInUnexplainedShadows();
        dropWithheldReviews();
        collectPicks();
    }

  private:
    // ---- views ----------------------------------------------------------
    void planViews();
    void prepareViews();
    void alignViews(int v0, int v1);
    const CellIndices& cellsOf(int v) const {
        return v < nc_         ? clusters_[v]
               : v < nc_ + nu_ ? unions_[v - nc_]
               : v < nv_       ? unselected_.cells[v - nc_ - nu_]
                               : neighbour_unions_[v - nv_];
    }
    // A reviewed cluster crowded by its own cells is not aligned at all.
    bool skipped(int v) const {
        return v >= nc_ + nu_ && v < nv_ && own_crowding_[v - nc_ - nu_] > 0;
    }
    const Alignment* alignmentsOf(int v) const {
        return &pairs_[static_cast<std::size_t>(v) * nt_];
    }
    ClusterMatch score(int v) const {
        return scoreView(scene_, views_[v], alignmentsOf(v), prepared_, templates_, params_);
    }
    double upOf(int v) const { return views_[v].projection.towardSensor(); }
    WinnerTop topOf(const ClusterMatch& w, int v) const {
        const int t = w.pick.template_index;
        return winnerTop(scene_, views_[v].projection, prepared_[t], w.scores[t].T_world_part);
    }

    // ---- decisions --------------------------------------------------------
    void gate(ClusterMatch& m, int v, bool overrules);
    void judge(ClusterMatch& m, int v, int cluster, const WinnerTop& top,
               const std::vector<int>& own_pieces, bool overrules);
    void decide(int c);
    void review(int h);
    void decideAll() {
        out_.clusters.resize(nc_);
        chosen_view_.resize(nc_);
        judged_own_.resize(nc_);
        reviewed_.resize(nr_);
        arena_.execute([&] {
            tbb::parallel_for(0, nc_, [&](int c) { decide(c); });
            tbb::parallel_for(0, nr_, [&](int h) { review(h); });
        });
    }
    void joinNeighbours();
    // The selected cluster s is a piece of the part matched with cluster c.
    void takePiece(int c, int s) {
        out_.clusters[c].joined_clusters.push_back(s);
        out_.clusters[s].piece_of = c;
        out_.clusters[s].reason = "a piece of the part matched with cluster " + std::to_string(c);
    }
    void takeExplainedPieces();
    bool ownLowerPiece(int c, int h) const;
    void joinHiddenPieces();
    void appendReviews();
    void poseModels();
    std::vector<const CellIndices*> piecesOfMatch(int c) const;
    void withholdCrowdedPicks();
    void withholdInUnexplainedShadows();
    void dropWithheldReviews();
    void collectPicks();

    const RangeMap& scene_;
    const std::vector<CellIndices>& clusters_;
    const std::vector<Template>& templates_;
    const MatchingParams& params_;
    const UnselectedClusters& unselected_;
    MatchResult& out_;
    const int nt_, nc_;
    int nu_ = 0, nr_ = 0, nv_ = 0;
    tbb::task_arena arena_;

    // Per cluster: its fragments and shared fragments (indices into
    // unselected_.cells), and its fragment unions to try, in order (views).
    std::vector<std::vector<int>> fragments_of_, shared_of_, union_views_;
    std::vector<CellIndices> unions_;             // the cells of each fragment union
    std::vector<std::vector<int>> union_pieces_;  // each union's unselected clusters
    std::vector<CellBox> unselected_box_;         // per unselected cluster
    std::vector<CellIndices> neighbour_unions_;   // views from nv_ on
    std::vector<PreparedTemplate> prepared_;
    std::vector<ClusterView> views_;
    std::vector<Alignment> pairs_;
    std::vector<int> own_crowding_;   // per reviewed cluster
    std::vector<PosedModel> models_;  // poseModels
    int aligned_views_ = 0;           // views that templates were aligned to

    std::vector<int> chosen_view_;  // per match: the view its scores are of
    // Per cluster: the unselected clusters that are its own pieces (no
    // hidden piece), as the last judgment took them.
    std::vector<std::vector<int>> judged_own_;
    std::vector<ClusterMatch> reviewed_;  // per unselected cluster
    std::vector<bool> taken_;             // per unselected cluster: a selected match's piece
};

// Views: the clusters, then each cluster with fragments joined to it, then
// (review_occluded) every unselected cluster on its own. Per cluster, its
// unions to try in order: with the shared fragments too (unselected clusters
// under it and under others: a knob's foot that a neighbour beside it also
// seems to cover), then with its own fragments only.
void ClusterMatcher::planViews() {
    fragments_of_ = unselected_.fragments_of;
    fragments_of_.resize(nc_);
    shared_of_ = unselected_.shared_fragments_of;
    shared_of_.resize(nc_);
    union_views_.resize(nc_);
    auto addUnion = [&](int c, std::vector<int> pieces) {
        std::vector<const CellIndices*> cells = {&clusters_[c]};
        for (int f : pieces) cells.push_back(&unselected_.cells[f]);
        union_views_[c].push_back(nc_ + static_cast<int>(unions_.size()));
        unions_.push_back(cellUnion(cells));
        union_pieces_.push_back(std::move(pieces));
    };
    for (int c = 0; params_.join_fragments && c < nc_; ++c) {
        if (!shared_of_[c].empty()) {
            std::vector<int> all = fragments_of_[c];
            all.insert(all.end(), shared_of_[c].begin(), shared_of_[c].end());
            addUnion(c, std::move(all));
        }
        if (!fragments_of_[c].empty()) addUnion(c, fragments_of_[c]);
    }
    for (const CellIndices& cells : unselected_.cells)
        unselected_box_.push_back(boundingBox(scene_, cells));
    nu_ = static_cast<int>(unions_.size());
    nr_ = params_.review_occluded ? static_cast<int>(unselected_.cells.size()) : 0;
    nv_ = nc_ + nu_ + nr_;
}

// The templates prepared and the views made, on the pool; then each
// reviewed cluster's crowding by its own cells.
void ClusterMatcher::prepareViews() {
    prepared_.resize(nt_);
    views_.resize(nv_);
    pairs_.resize(static_cast<std::size_t>(nt_) * nv_);
    own_crowding_.assign(nr_, 0);
    arena_.execute([&] {
        tbb::parallel_for(0, nt_ + nv_, [&](int i) {
            if (i < nt_) {
                prepared_[i] = prepareTemplate(templates_[i], params_);
            } else {
                views_[i - nt_] = makeClusterView(scene_, cellsOf(i - nt_), params_);
            }
        });
        // A reviewed cluster whose own cells are crowded is crowded under any
        // pose that covers them (the aligned outline holds them at their
        // heights): it is not aligned at all. Unless what crowds it may be
        // an identified part (crowding_check unidentified), which is known
        // only once every match is.
        if (params_.crowding_check == "unidentified") return;
        tbb::parallel_for(0, nr_, [&](int h) {
            const ClusterView& view = views_[nc_ + nu_ + h];
            if (!view.ok) return;
            std::vector<Eigen::Vector3f> own;
            own.reserve(view.count);
            for (const Eigen::Vector3f& p : view.points)
                if (!std::isnan(p.z())) own.push_back(p);
            own_crowding_[h] = crowdingCells(scene_, view, own, Eigen::Isometry3d::Identity(),
                                             params_.clearance_cells, params_.cover_margin_mm);
        });
    });
}

// Every template on views [v0, v1), inside the arena.
void ClusterMatcher::alignViews(int v0, int v1) {
    // Without the check there is no bound to use: every pair at once.
    if (params_.fine_check_ef_margin_mm <= 0.0 || params_.fine_check_round <= 0 || nt_ < 2) {
        tbb::parallel_for(v0 * nt_, v1 * nt_, [&](int i) {
            if (!skipped(i / nt_))
                pairs_[i] = alignTemplate(prepared_[i % nt_], views_[i / nt_], params_);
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
        const std::vector<int> order = byAreaGap(views_[v], prepared_);
        Alignment* row = &pairs_[static_cast<std::size_t>(v) * nt_];
        const int first = order[0];
        row[first] = alignTemplate(prepared_[first], views_[v], params_);
        const double bound =
            candidateError(scene_, views_[v], prepared_[first], row[first], params_) +
            params_.ef_tie_mm + params_.fine_check_ef_margin_mm;
        tbb::parallel_for(1, nt_, [&](int k) {
            row[order[k]] = alignTemplate(prepared_[order[k]], views_[v], params_, bound);
        });
    });
}

// The gates of an identified match m of view v: its hidden piece, cover and
// edge, and the clear rule if m overrules segmentation, else the crowding
// and dark-contact checks if set to all. Sets covered, pose_uncertain and
// reason.
void ClusterMatcher::gate(ClusterMatch& m, int v, bool overrules) {
    const int t = m.pick.template_index;
    m.reason = "assigned";
    m.pose_uncertain = false;
    std::string reason = coverReason(m.scores[t].cover, m.hidden_piece, params_);
    if (reason.empty() && overrules)
        reason = clearReason(scene_, views_[v], prepared_[t], m, params_);
    if (reason.empty() && !overrules && params_.crowding_check == "all")
        reason = crowdedReason(scene_, views_[v], prepared_[t], m, params_);
    if (reason.empty() && !overrules && params_.dark_contact_check == "all")
        reason = darkContactReason(scene_, views_[v], prepared_[t], m, params_);
    m.covered = !reason.empty();
    if (m.covered) {
        m.reason = reason;
    } else if (m.at_edge) {
        m.reason = "at the edge of the scan: the part may be cut";
    } else if (std::string why = poseUncertainReason(m, templates_, params_); !why.empty()) {
        m.pose_uncertain = true;
        m.reason = std::move(why);
    }
}

// An identified match's pick and disparity, its hidden piece other than
// own_pieces (from its winner's top surface `top`), its edge test, then the
// gates. own_pieces is kept (judged_own_) for the own lower pieces of
// joinHiddenPieces.
void ClusterMatcher::judge(ClusterMatch& m, int v, int cluster, const WinnerTop& top,
                           const std::vector<int>& own_pieces, bool overrules) {
    if (cluster >= 0) judged_own_[cluster] = own_pieces;
    const int t = m.pick.template_index;
    m.hidden_piece =
        hiddenPiece(scene_, top, upOf(v), unselected_, unselected_box_, own_pieces, params_);
    m.pick = makePick(cluster, t, templates_[t], m.scores[t], views_[v]);
    m.pick.covered_cells = m.scores[t].cover.covered_cells;
    m.disparity = std::move(pairs_[static_cast<std::size_t>(v) * nt_ + t].disparity);
    m.at_edge = nearEdge(scene_, cellsOf(v), params_.edge_margin_cells);
    gate(m, v, overrules);
}

// Cluster c's match: the first of its fragment unions whose winner explains
// the cluster and every piece on its own (a part lying on another is never
// explained by either's template over both), else the cluster alone.
void ClusterMatcher::decide(int c) {
    ClusterMatch& m = out_.clusters[c];
    int v = c;
    const double up = upOf(c);
    WinnerTop top;
    const std::vector<int>* own_pieces = &fragments_of_[c];
    for (int u : union_views_[c]) {
        ClusterMatch joined = score(u);
        if (!joined.assigned) continue;
        WinnerTop joined_top = topOf(joined, u);
        const std::vector<int>& pieces = union_pieces_[u - nc_];
        auto piece = [&](int f) {
            return explains(scene_, joined_top, up, unselected_.cells[f], params_);
        };
        if (!explains(scene_, joined_top, up, clusters_[c], params_) ||
            !std::all_of(pieces.begin(), pieces.end(), piece))
            continue;
        m = std::move(joined);
        m.joined_fragments = true;
        // The shared pieces joined beyond segmentation's fragments.
        m.joined_unselected.assign(pieces.begin() + fragments_of_[c].size(), pieces.end());
        top = std::move(joined_top);
        own_pieces = &pieces;
        v = u;
        break;
    }
    if (v == c) {
        m = score(c);
        if (m.assigned) top = topOf(m, c);
    }
    chosen_view_[c] = v;
    if (m.assigned) judge(m, v, c, top, *own_pieces, m.joined_fragments);
}

// Unselected cluster h on its own: picked only if its winner passes every
// test above and is in the clear (clearReason).
void ClusterMatcher::review(int h) {
    const int v = nc_ + nu_ + h;
    ClusterMatch& m = reviewed_[h];
    if (own_crowding_[h] > 0) {
        m.reviewed = h;
        m.crowding_cells = own_crowding_[h];
        m.reason = "not reviewed: another surface is higher than its own cells close to them";
        return;
    }
    m = score(v);
    m.reviewed = h;
    if (!m.assigned) return;
    // Its own fragments (under it only) are pieces of it, not hidden ones.
    std::vector<int> own = {h};
    if (static_cast<std::size_t>(h) < unselected_.unselected_fragments_of.size()) {
        const std::vector<int>& f = unselected_.unselected_fragments_of[h];
        own.insert(own.end(), f.begin(), f.end());
    }
    judge(m, v, -1, topOf(m, v), own, true);
    if (!m.withheld()) m.reason = "assigned (judged occluded by segmentation, found in the clear)";
}

// Unidentified pieces of one part in no occlusion relation: each
// unidentified selected cluster with the unidentified clusters it touches
// (pieceUnions). Piece ids: k < nc the selected cluster k, nc + h the
// unselected cluster h. Unidentified: a selected cluster without a winner, or
// whose winner is covered (by the piece beside it, it may be: an L bracket's
// base alone fits the bracket lying flat, 21 mm off, and its standing arm's
// top covers that), an unselected one that no match holds (as a fragment or
// hidden piece), whatever its review found: a union that one template
// explains whole is the better reading of a piece that also fits on its own
// (an L bracket's lying arm, split off from its standing one, fits the
// bracket alone, covered by that arm: seed 16; or in the clear until its
// crowding is judged: seed 83). A union replaces a match only if its winner
// explains every piece; a review it takes is no match of its own.
void ClusterMatcher::joinNeighbours() {
    const int nc = nc_;
    std::vector<uint8_t> open(static_cast<std::size_t>(nc) + unselected_.cells.size(), 1);
    for (int c = 0; c < nc; ++c) {
        const ClusterMatch& m = out_.clusters[c];
        open[c] = (!m.assigned || m.covered) && views_[c].ok;
        if (m.hidden_piece >= 0) open[nc + m.hidden_piece] = 0;
        if (m.joined_fragments)
            for (int f : fragments_of_[c]) open[nc + f] = 0;
        for (int h : m.joined_unselected) open[nc + h] = 0;
    }
    const std::vector<uint8_t> want(open.begin(), open.begin() + nc);
    std::vector<PieceUnion> joins = pieceUnions(
        touchingPieces(scene_, clusters_, unselected_.cells, want, params_.neighbour_gap_cells),
        open);
    auto pieceCells = [&](int id) -> const CellIndices& {
        return id < nc ? clusters_[id] : unselected_.cells[id - nc];
    };
    // A union no template can overlap enough by area alone is no part.
    auto sized = [&](const PieceUnion& j) {
        const GridProjection& g = views_[j.anchor].projection;
        std::size_t n = clusters_[j.anchor].size();
        for (int id : j.pieces) n += pieceCells(id).size();
        const double area = g.pinhole ? 0.0 : n * g.dx_mm * g.dy_mm;
        return std::any_of(prepared_.begin(), prepared_.end(),
                           [&](const PreparedTemplate& p) { return areasAllowOverlap(p, area); });
    };
    joins.erase(
        std::remove_if(joins.begin(), joins.end(), [&](const PieceUnion& j) { return !sized(j); }),
        joins.end());
    for (const PieceUnion& j : joins) {
        std::vector<const CellIndices*> cells = {&clusters_[j.anchor]};
        for (int id : j.pieces) cells.push_back(&pieceCells(id));
        neighbour_unions_.push_back(cellUnion(cells));
    }
    const int nv = nv_, nj = static_cast<int>(joins.size());
    views_.resize(nv + nj);
    pairs_.resize(static_cast<std::size_t>(nt_) * (nv + nj));
    std::vector<ClusterMatch> joined(nj);
    std::vector<WinnerTop> joined_top(nj);
    std::vector<uint8_t> every(nj, 0);  // the winner explains every piece
    arena_.execute([&] {
        tbb::parallel_for(nv, nv + nj,
                          [&](int v) { views_[v] = makeClusterView(scene_, cellsOf(v), params_); });
        alignViews(nv, nv + nj);
        tbb::parallel_for(0, nj, [&](int j) {
            const int v = nv + j;
            joined[j] = score(v);
            if (!joined[j].assigned) return;
            joined_top[j] = topOf(joined[j], v);
            const double up = upOf(v);
            every[j] = explains(scene_, joined_top[j], up, clusters_[joins[j].anchor], params_) &&
                       std::all_of(joins[j].pieces.begin(), joins[j].pieces.end(), [&](int id) {
                           return explains(scene_, joined_top[j], up, pieceCells(id), params_);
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
    std::vector<uint8_t> used(static_cast<std::size_t>(nc) + unselected_.cells.size(), 0);
    for (int j : order) {
        const int c = joins[j].anchor;
        const std::vector<int>& pieces = joins[j].pieces;
        if (!every[j] || used[c] ||
            std::any_of(pieces.begin(), pieces.end(), [&](int id) { return used[id]; }))
            continue;
        used[c] = 1;
        ClusterMatch& m = out_.clusters[c];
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
        chosen_view_[c] = nv + j;
        judge(m, nv + j, c, joined_top[j], own, true);
    }
    takeExplainedPieces();
}

// Last of the neighbour joins, an unidentified cluster that an identified
// match's winner explains is a piece of that part.
void ClusterMatcher::takeExplainedPieces() {
    std::vector<WinnerTop> tops(nc_);
    std::vector<uint8_t> have_top(nc_, 0);
    for (int s = 0; s < nc_; ++s) {
        if (out_.clusters[s].assigned || out_.clusters[s].piece_of >= 0) continue;
        for (int c = 0; c < nc_; ++c) {
            ClusterMatch& m = out_.clusters[c];
            if (c == s || !m.assigned) continue;
            if (!have_top[c]) {
                tops[c] = topOf(m, chosen_view_[c]);
                have_top[c] = 1;
            }
            if (!explains(scene_, tops[c], upOf(chosen_view_[c]), clusters_[s], params_)) continue;
            takePiece(c, s);
            break;
        }
    }
}

// A hidden piece under nothing but the match's own clusters (a knob on its
// side: segmentation split the head in two selected clusters, and the foot
// beside it lies under both) is the part's own lower piece, not one under
// another part.
bool ClusterMatcher::ownLowerPiece(int c, int h) const {
    const std::size_t k = static_cast<std::size_t>(h);
    if (k >= unselected_.over_selected.size() || k >= unselected_.over_unselected.size())
        return false;
    const std::vector<int>& over = unselected_.over_selected[k];
    const std::vector<int>& own = out_.clusters[c].joined_clusters;
    return !over.empty() && unselected_.over_unselected[k].empty() &&
           std::all_of(over.begin(), over.end(), [&](int s) {
               return s == c || std::find(own.begin(), own.end(), s) != own.end();
           });
}

// A match's own lower pieces join it; it then overrules segmentation's
// judgment of them and must be in the clear. A hidden piece under other
// clusters too is still the part's (its winner explains it) unless another
// match holds it as well: it joins the match, so that the part is one
// cluster, and the match stays covered by it (the piece may lie under
// another part). The gates run again on the view of all the match's pieces,
// so that none of them is taken for a surface over or beside the part.
void ClusterMatcher::joinHiddenPieces() {
    std::vector<int> holders(unselected_.cells.size(), 0);  // matches holding each piece
    for (int c = 0; c < nc_; ++c) {
        const ClusterMatch& m = out_.clusters[c];
        if (m.hidden_piece >= 0) ++holders[m.hidden_piece];
        if (m.joined_fragments)
            for (int f : fragments_of_[c]) ++holders[f];
        for (int h : m.joined_unselected) ++holders[h];
    }
    aligned_views_ = static_cast<int>(views_.size());
    for (int c = 0; c < nc_; ++c) {
        ClusterMatch& m = out_.clusters[c];
        const int first_hidden = m.hidden_piece;
        auto joinable = [&](int h) {
            return ownLowerPiece(c, h) || holders[h] == (h == first_hidden ? 1 : 0);
        };
        if (!m.assigned || m.hidden_piece < 0 || !joinable(m.hidden_piece)) continue;
        const int v = chosen_view_[c];
        const WinnerTop top = topOf(m, v);
        const double up = upOf(v);
        int under_another = -1;  // the first joined piece under another part's cluster
        while (m.hidden_piece >= 0 && joinable(m.hidden_piece)) {
            if (under_another < 0 && !ownLowerPiece(c, m.hidden_piece))
                under_another = m.hidden_piece;
            judged_own_[c].push_back(m.hidden_piece);
            m.joined_unselected.push_back(m.hidden_piece);
            m.hidden_piece =
                hiddenPiece(scene_, top, up, unselected_, unselected_box_, judged_own_[c], params_);
        }
        if (m.hidden_piece < 0) m.hidden_piece = under_another;
        std::vector<const CellIndices*> pieces = {&cellsOf(v)};
        for (int s : m.joined_clusters) pieces.push_back(&clusters_[s]);
        for (int h : judged_own_[c]) pieces.push_back(&unselected_.cells[h]);
        const CellIndices whole = cellUnion(pieces);
        views_.push_back(makeClusterView(scene_, whole, params_));
        chosen_view_[c] = static_cast<int>(views_.size()) - 1;
        m.at_edge = nearEdge(scene_, whole, params_.edge_margin_cells);
        const int t = m.pick.template_index;
        TemplateScore& w = m.scores[t];
        w.cover = checkCover(scene_, views_.back(), prepared_[t].points, w.T_world_part,
                             params_.cover_margin_mm, prepared_[t].modelOutline());
        m.pick.covered_cells = w.cover.covered_cells;
        gate(m, chosen_view_[c], true);
    }
}

// Each review's outcome for the log; a reviewed cluster found in the clear
// becomes a match of its own, unless a selected match took it as a fragment
// or found it to be a hidden piece of its part (then it is that part's).
void ClusterMatcher::appendReviews() {
    taken_.assign(nr_, false);
    out_.review_outcomes.resize(nr_);
    for (int c = 0; c < nc_ && nr_ > 0; ++c) {
        const ClusterMatch& m = out_.clusters[c];
        if (m.hidden_piece >= 0) taken_[m.hidden_piece] = true;
        if (m.joined_fragments)
            for (int f : fragments_of_[c]) taken_[f] = true;
        for (int h : m.joined_unselected) taken_[h] = true;
    }
    for (int h = 0; h < nr_; ++h) {
        ClusterMatch& m = reviewed_[h];
        out_.review_outcomes[h] = taken_[h]    ? "a piece of a selected cluster's part"
                                  : m.assigned ? identifiedOutcome(m)
                                               : m.reason;
        if (taken_[h] || !m.assigned || m.withheld()) continue;
        m.pick.cluster = static_cast<int>(out_.clusters.size());
        chosen_view_.push_back(nc_ + nu_ + h);
        out_.clusters.push_back(std::move(m));
    }
}

// The aligned models no pick may lie under (model_cover_check) or crowd
// (crowding_check unidentified): of every match, of the reviews that were
// neither picked nor taken, and of each candidate of a cluster left
// unidentified with candidates (ambiguous, or EF too high: it may hold any
// of them).
void ClusterMatcher::poseModels() {
    struct Job {
        const ClusterMatch* match;
        int cluster, view, t;
    };
    std::vector<Job> jobs;
    for (int c = 0; c < static_cast<int>(out_.clusters.size()); ++c) {
        const ClusterMatch& m = out_.clusters[c];
        if (m.assigned) {
            jobs.push_back({&m, c, chosen_view_[c], m.pick.template_index});
        } else if (m.piece_of < 0 && c < nc_) {
            for (const TemplateScore& s : m.scores)
                if (s.candidate) jobs.push_back({&m, c, chosen_view_[c], s.template_index});
        }
    }
    for (int h = 0; h < nr_; ++h)
        if (!taken_[h] && reviewed_[h].assigned && reviewed_[h].withheld())
            jobs.push_back({&reviewed_[h], -1, nc_ + nu_ + h, reviewed_[h].pick.template_index});
    models_.assign(jobs.size(), PosedModel{});
    arena_.execute([&] {
        tbb::parallel_for(0, static_cast<int>(jobs.size()), [&](int j) {
            const Job& job = jobs[j];
            models_[j] = posedModel(scene_, views_[job.view].projection, prepared_[job.t],
                                    templates_[job.t].part, job.match->scores[job.t].T_world_part,
                                    job.cluster);
            models_[j].identified = job.match->assigned;
        });
    });
}

// crowding_check unidentified: every pick not withheld yet, against the
// surfaces no other identified model holds and against the models close to
// its own (crowdedByUnidentifiedReason).
void ClusterMatcher::withholdCrowdedPicks() {
    std::vector<int> model_of(out_.clusters.size(), -1);
    for (std::size_t j = 0; j < models_.size(); ++j)
        if (models_[j].cluster >= 0 && models_[j].identified)
            model_of[static_cast<std::size_t>(models_[j].cluster)] = static_cast<int>(j);
    arena_.execute([&] {
        tbb::parallel_for(0, static_cast<int>(out_.clusters.size()), [&](int c) {
            ClusterMatch& m = out_.clusters[c];
            if (!m.assigned || m.withheld()) return;
            const int t = m.pick.template_index;
            const ClusterView& view = views_[chosen_view_[c]];
            // Every match is posed (poseModels); without its model, the raw
            // scene's test.
            std::string why = model_of[c] < 0
                                  ? crowdedReason(scene_, view, prepared_[t], m, params_)
                                  : crowdedByUnidentifiedReason(
                                        scene_, view, prepared_[t], cellUnion(piecesOfMatch(c)), m,
                                        models_[model_of[c]], models_, params_);
            if (why.empty()) return;
            m.covered = true;
            m.reason = std::move(why);
        });
    });
}

// The cell sets of the pieces match c took as its part's (fragments, joined
// clusters, hidden or touching pieces: each one its winner explains), not
// its own cluster.
std::vector<const CellIndices*> ClusterMatcher::piecesOfMatch(int c) const {
    const ClusterMatch& m = out_.clusters[c];
    std::vector<const CellIndices*> sets;
    for (int k : m.joined_clusters) sets.push_back(&clusters_[k]);
    for (int h : m.joined_unselected) sets.push_back(&unselected_.cells[h]);
    if (m.joined_fragments && c < nc_)
        for (int f : fragments_of_[c]) sets.push_back(&unselected_.cells[f]);
    return sets;
}

// The cells of every identified part (its clusters and the pieces it took).
// A shadow on a pick that reaches a higher surface none of them holds may
// hide the overhang of a part no match identified (seed 74 at the filter's
// former alpha 1: a T part the statistical filter removed whole lies over an
// L bracket's edge in the bracket's shadow).
void ClusterMatcher::withholdInUnexplainedShadows() {
    std::vector<uint8_t> identified(scene_.size(), 0);
    auto mark = [&](const CellIndices& cells) {
        for (CellIndex i : cells) identified[static_cast<std::size_t>(i)] = 1;
    };
    for (int c = 0; c < static_cast<int>(out_.clusters.size()); ++c) {
        const ClusterMatch& m = out_.clusters[c];
        if (!m.assigned) continue;
        if (c < nc_) mark(clusters_[c]);
        if (m.reviewed >= 0) mark(unselected_.cells[m.reviewed]);
        for (const CellIndices* cells : piecesOfMatch(c)) mark(*cells);
    }
    arena_.execute([&] {
        tbb::parallel_for(0, static_cast<int>(out_.clusters.size()), [&](int c) {
            ClusterMatch& m = out_.clusters[c];
            if (!m.assigned || m.withheld()) return;
            const int t = m.pick.template_index;
            const int dark = darkContactCells(
                scene_, views_[chosen_view_[c]], prepared_[t].outline(), m.scores[t].T_world_part,
                params_.clear_shadow_reach_cells, params_.cover_margin_mm, &identified);
            if (dark == 0) return;
            m.covered = true;
            m.dark_contact_cells = dark;
            m.reason = "may be covered: " + std::to_string(dark) +
                       " unseen cells of it lie in a shadow that reaches a surface no "
                       "identified part holds";
        });
    });
}

// A review the tests after appendReviews withheld is no selected cluster
// after all: it leaves the matches again (its outcome stays in the log), so
// that segmentation's judgment of it stands in every count.
void ClusterMatcher::dropWithheldReviews() {
    std::size_t kept = static_cast<std::size_t>(nc_);
    for (std::size_t c = kept; c < out_.clusters.size(); ++c) {
        ClusterMatch& m = out_.clusters[c];
        if (m.withheld()) {
            out_.review_outcomes[static_cast<std::size_t>(m.reviewed)] = identifiedOutcome(m);
            continue;
        }
        m.pick.cluster = static_cast<int>(kept);
        chosen_view_[kept] = chosen_view_[c];
        if (kept != c) out_.clusters[kept] = std::move(m);
        ++kept;
    }
    out_.clusters.resize(kept);
    chosen_view_.resize(kept);
}

// One pick per part, in pick order. Fragments of one part split by
// segmentation align to the same pose: the pick is its largest fragment's.
void ClusterMatcher::collectPicks() {
    for (int c = 0; c < static_cast<int>(out_.clusters.size()); ++c) {
        ClusterMatch& m = out_.clusters[c];
        if (!m.assigned || m.withheld()) continue;
        const int v = chosen_view_[c], t = m.pick.template_index;
        const Eigen::Vector3d centre = m.pick.T_world_part * prepared_[t].centroid;
        auto same = std::find_if(out_.picks.begin(), out_.picks.end(), [&](const Pick& q) {
            return q.part == m.pick.part &&
                   (q.T_world_part * prepared_[q.template_index].centroid - centre).norm() <
                       kSamePartMm;
        });
        if (same == out_.picks.end()) {
            out_.picks.push_back(m.pick);
            continue;
        }
        ClusterMatch& other = out_.clusters[same->cluster];
        if (views_[v].count > views_[chosen_view_[same->cluster]].count) {
            other.same_part_as = c;
            other.reason = "the same part as cluster " + std::to_string(c);
            *same = m.pick;
        } else {
            m.same_part_as = same->cluster;
            m.reason = "the same part as cluster " + std::to_string(same->cluster);
        }
    }
    const bool by_height = params_.pick_order == "highest";
    std::stable_sort(out_.picks.begin(), out_.picks.end(), [&](const Pick& a, const Pick& b) {
        return by_height ? a.top_z_mm > b.top_z_mm : a.error_mm < b.error_mm;
    });
    out_.alignments =
        nt_ *
        (aligned_views_ - static_cast<int>(std::count_if(own_crowding_.begin(), own_crowding_.end(),
                                                         [](int n) { return n > 0; })));
}

}  // namespace

MatchResult matchClusters(const RangeMap& scene, const std::vector<CellIndices>& clusters,
                          const std::vector<Template>& templates, const MatchingParams& params,
                          const UnselectedClusters& unselected) {
    MatchResult out;
    const auto start = std::chrono::steady_clock::now();
    if (!isValid(params, &out.message)) return out;
    ClusterMatcher(scene, clusters, templates, params, unselected, out).run();
    out.ok = true;
    out.message = std::to_string(out.picks.size()) + " of " + std::to_string(clusters.size()) +
                  " clusters assigned";
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace pickcell
