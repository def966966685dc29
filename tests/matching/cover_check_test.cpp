// The safety gate of matching/cover_check.h on hand-built height maps: a
// square part of known footprint, with and without something lying over it.
#include "matching/cover_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "matching/cluster_view.h"
#include "matching/gates.h"
#include "matching/match.h"

namespace pickcell {
namespace {

constexpr double kCell = 0.5;  // mm per cell, both axes

// A 60 x 60 height map, plate missing, with a 20 x 20 cell square part at
// rows/cols [20, 40) and height 5 mm; its template is the same square.
struct SquareScene {
    RangeMap map{60, 60};
    CellIndices part;
    std::vector<Eigen::Vector3f> template_points;

    SquareScene() {
        for (int r = 20; r < 40; ++r) {
            for (int c = 20; c < 40; ++c) {
                map.at(r, c) = {float(c * kCell), float(r * kCell), 5.0f};
                part.push_back(map.index(r, c));
                template_points.emplace_back(c * kCell, r * kCell, 5.0f);
            }
        }
    }
    // Another object's surface at height z over rows [r0, r1) x cols [c0, c1).
    void lay(int r0, int r1, int c0, int c1, float z) {
        for (int r = r0; r < r1; ++r) {
            for (int c = c0; c < c1; ++c) map.at(r, c) = {float(c * kCell), float(r * kCell), z};
        }
    }
    CoverCheck check(const CellIndices& cluster, double margin_mm = 1.0) const {
        const ClusterView view = makeClusterView(map, cluster, MatchingParams{});
        EXPECT_TRUE(view.ok);
        return checkCover(map, view, template_points, Eigen::Isometry3d::Identity(), margin_mm);
    }
};

// The cluster is what segmentation left of the part: its cells not under `other`.
CellIndices visiblePart(const SquareScene& s, int r0, int r1, int c0, int c1) {
    CellIndices cells;
    for (CellIndex i : s.part) {
        const int r = s.map.rowOf(i), c = s.map.colOf(i);
        if (!(r >= r0 && r < r1 && c >= c0 && c < c1)) cells.push_back(i);
    }
    return cells;
}

// A flat template, 20 rows x `cols` columns of cells, 5 mm high (the part's height).
Template flatTemplate(const char* part, int id, int cols) {
    Template t;
    t.part = part;
    t.id = id;
    t.map = RangeMap(20, cols);
    t.map.grid = {0.0, kCell, 0.0, kCell};
    for (int r = 0; r < 20; ++r) {
        for (int c = 0; c < cols; ++c) t.map.at(r, c) = {float(c * kCell), float(r * kCell), 5.0f};
    }
    return t;
}

// The template with a checkerboard ripple of +-0.05 mm: EF 0.05 mm at the
// right pose on the flat square, above a flat template's.
Template rippled(Template t) {
    for (int r = 0; r < t.map.rows(); ++r) {
        for (int c = 0; c < t.map.cols(); ++c) t.map.at(r, c).z += (r + c) % 2 ? 0.05f : -0.05f;
    }
    return t;
}

// One thread, no edge margin: the hand-built scenes are small.
MatchingParams smallSceneParams() {
    MatchingParams params;
    params.threads = 1;
    params.edge_margin_cells = 0;
    return params;
}

TEST(CoverCheck, ALonePartIsNotCovered) {
    const SquareScene s;
    const CoverCheck c = s.check(s.part);
    EXPECT_EQ(c.footprint_cells, 400);
    EXPECT_EQ(c.covered_cells, 0);
}

TEST(CoverCheck, CountsEveryCellUnderAnotherSurface) {
    SquareScene s;
    s.lay(30, 45, 35, 50, 9.0f);  // a plate over the part's corner: 10 x 5 of its cells
    const CoverCheck c = s.check(visiblePart(s, 30, 45, 35, 50));
    EXPECT_EQ(c.covered_cells, 50);
}

TEST(CoverCheck, ANeighbourBesideOrBelowCoversNothing) {
    SquareScene s;
    s.lay(20, 40, 41, 55, 20.0f);  // taller, but beside the part
    s.lay(5, 19, 20, 40, 2.0f);    // lower, beside
    EXPECT_EQ(s.check(s.part).covered_cells, 0);
}

TEST(CoverCheck, StraySpecksOverThePartAreNoCover) {
    SquareScene s;
    s.lay(25, 26, 25, 26, 30.0f);  // two outliers, far apart
    s.lay(35, 36, 30, 31, 30.0f);
    CellIndices cluster = visiblePart(s, 25, 26, 25, 26);
    cluster.erase(std::find(cluster.begin(), cluster.end(), s.map.index(35, 30)));
    EXPECT_EQ(s.check(cluster).covered_cells, 0);
}

TEST(CoverCheck, SurfacesWithinTheMarginAreNotCovers) {
    SquareScene s;
    s.lay(20, 25, 20, 40, 5.6f);  // 0.6 mm above the part's surface: noise, not a part
    const CellIndices cluster = visiblePart(s, 20, 25, 20, 40);
    EXPECT_EQ(s.check(cluster, 1.0).covered_cells, 0);
    EXPECT_EQ(s.check(cluster, 0.5).covered_cells, 100);
}

// The scan saw the square's top only; the model knows 2 more cells of flank on
// every side (its silhouette, rows/cols [18, 42)). A neighbour lying over the
// flank at cols [40, 44) is found over the silhouette (shrunk by one cell:
// cols 40, 20 rows), not over the scanned points; one beside it is no cover.
TEST(CoverCheck, TheSilhouetteFindsCoverOverAFlankTheScanMissed) {
    SquareScene s;
    std::vector<Eigen::Vector3f> silhouette;
    for (int r = 18; r < 42; ++r) {
        for (int c = 18; c < 42; ++c) silhouette.emplace_back(c * kCell, r * kCell, 5.0f);
    }
    s.lay(20, 40, 40, 44, 9.0f);
    const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    EXPECT_EQ(checkCover(s.map, view, s.template_points, I, 1.0).covered_cells, 0);
    const CoverCheck c = checkCover(s.map, view, s.template_points, I, 1.0, silhouette);
    EXPECT_EQ(c.covered_cells, 20);
    EXPECT_EQ(c.footprint_cells, 400);  // the other counts stay on the scanned points

    SquareScene beside;
    beside.lay(20, 40, 42, 50, 9.0f);
    const ClusterView beside_view = makeClusterView(beside.map, beside.part, MatchingParams{});
    EXPECT_EQ(checkCover(beside.map, beside_view, beside.template_points, I, 1.0, silhouette)
                  .covered_cells,
              0);
}

// A piece of the part the template scan never saw (its own shadow there, the
// scene seen from another yaw) is explained by the silhouette's top surface;
// a surface at another height is not.
TEST(CoverCheck, TheSilhouetteExplainsCellsTheScanMissed) {
    SquareScene s;
    s.lay(20, 40, 40, 44, 5.0f);  // the part's flank: in the silhouette, not in the scan
    s.lay(20, 40, 44, 48, 8.0f);  // something else beside it
    std::vector<Eigen::Vector3f> silhouette;
    for (int r = 20; r < 40; ++r) {
        for (int c = 20; c < 44; ++c) silhouette.emplace_back(c * kCell, r * kCell, 5.0f);
    }
    CellIndices flank, beside;
    for (int r = 20; r < 40; ++r) {
        for (int c = 41; c < 44; ++c)
            flank.push_back(s.map.index(r, c));  // beyond the 1-cell reach
        for (int c = 44; c < 48; ++c) beside.push_back(s.map.index(r, c));
    }
    const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    const auto top = templateTop(s.map, view.projection, s.template_points, I);
    const auto outline = templateTop(s.map, view.projection, silhouette, I);
    const double up = view.projection.towardSensor();
    EXPECT_DOUBLE_EQ(explainedPercent(s.map, top, up, s.part, 0.5), 100.0);
    EXPECT_DOUBLE_EQ(explainedPercent(s.map, top, up, flank, 0.5), 0.0);
    EXPECT_DOUBLE_EQ(explainedPercent(s.map, top, up, flank, 0.5, &outline), 100.0);
    EXPECT_DOUBLE_EQ(explainedPercent(s.map, top, up, beside, 0.5, &outline), 0.0);
}

// Seen-through cells: where the sensor saw a surface below the aligned template.
TEST(CoverCheck, CountsCellsWhereTheSensorSawBelowTheTemplate) {
    SquareScene s;
    s.lay(20, 40, 40, 50, 0.0f);  // plate, seen beside the part
    const Eigen::Isometry3d shifted(Eigen::Translation3d(5 * kCell, 0, 0));
    const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
    const CoverCheck c = checkCover(s.map, view, s.template_points, shifted, 1.0);
    EXPECT_EQ(c.seen_through_cells, 100);  // 20 rows x 5 columns over the plate
    EXPECT_EQ(checkCover(s.map, view, s.template_points, Eigen::Isometry3d::Identity(), 1.0)
                  .seen_through_cells,
              0);
    // Over cells with no data (a shadow) nothing is seen through.
    SquareScene dark;
    const ClusterView dark_view = makeClusterView(dark.map, dark.part, MatchingParams{});
    EXPECT_EQ(
        checkCover(dark.map, dark_view, dark.template_points, shifted, 1.0).seen_through_cells, 0);
}

// A template larger than the part reaches the overlap threshold (OF 83 %), but
// the sensor sees the plate under its overhang: no candidate, no pick.
TEST(CoverCheck, ATemplateTheSensorSawThroughIsNoCandidate) {
    SquareScene s;
    for (int r = 0; r < 60; ++r) {
        for (int c = 0; c < 60; ++c) {
            if (!s.map.at(r, c).valid()) s.map.at(r, c) = {float(c * kCell), float(r * kCell), 0};
        }
    }
    const Template wide = flatTemplate("wide", 1, 24);
    MatchingParams params = smallSceneParams();
    const MatchResult strict = matchClusters(s.map, {s.part}, {wide}, params);
    ASSERT_TRUE(strict.ok) << strict.message;
    const TemplateScore& score = strict.clusters[0].scores[0];
    EXPECT_GE(score.overlap_percent, 70.0);
    EXPECT_TRUE(score.contradicted);
    EXPECT_GE(score.cover.seen_through_cells, 60);
    EXPECT_FALSE(strict.clusters[0].assigned);
    EXPECT_TRUE(strict.picks.empty());

    params.max_seen_through_percent = 100.0;  // the rule off: the paper's selection alone
    const MatchResult lax = matchClusters(s.map, {s.part}, {wide}, params);
    EXPECT_TRUE(lax.clusters[0].assigned);
    EXPECT_EQ(lax.picks.size(), 1u);
}

// Cells of the footprint the sensor saw nothing in: counted, and beyond
// max_unseen_percent the part may be covered (what hides there may lie over
// it): identified, no pick.
TEST(CoverCheck, AMostlyUnseenPartMayBeCoveredAndIsNotPicked) {
    SquareScene s;
    for (int r = 20; r < 40; ++r) {
        for (int c = 35; c < 40; ++c) s.map.at(r, c) = Point3f{};  // a shadow over 5 columns
    }
    const CellIndices seen = visiblePart(s, 20, 40, 35, 40);
    const ClusterView view = makeClusterView(s.map, seen, MatchingParams{});
    const CoverCheck c =
        checkCover(s.map, view, s.template_points, Eigen::Isometry3d::Identity(), 1.0);
    EXPECT_EQ(c.footprint_cells, 400);
    EXPECT_EQ(c.unseen_cells, 100);
    EXPECT_EQ(c.covered_cells, 0);

    const Template square = flatTemplate("square", 1, 20);
    MatchingParams params = smallSceneParams();
    const MatchResult m = matchClusters(s.map, {seen}, {square}, params);  // 25 % unseen
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_TRUE(m.clusters[0].covered);
    EXPECT_NE(m.clusters[0].reason.find("may be covered"), std::string::npos);
    EXPECT_TRUE(m.picks.empty());
    params.max_unseen_percent = 30.0;
    EXPECT_EQ(matchClusters(s.map, {seen}, {square}, params).picks.size(), 1u);
}

// EF at the noise floor is a tie: a flat patch smaller than the part fits its
// flat top as well as the part's own template; the higher OF wins.
TEST(CoverCheck, EqualErrorsAreDecidedByTheOverlap) {
    const SquareScene s;
    const std::vector<Template> templates = {flatTemplate("patch", 1, 15),
                                             flatTemplate("square", 2, 20)};
    MatchingParams params = smallSceneParams();
    const MatchResult m = matchClusters(s.map, {s.part}, templates, params);
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_NEAR(m.clusters[0].scores[0].overlap_percent, 75.0, 1.0);
    EXPECT_EQ(m.clusters[0].scores[0].error_mm, m.clusters[0].scores[1].error_mm);
    EXPECT_EQ(m.clusters[0].pick.part, "square");
    params.ef_tie_mm = 0.0;  // the paper's rule alone: the first lowest EF
    params.ambiguity_margin_percent = 0.0;
    params.max_continued_percent = 100.0;
    EXPECT_EQ(matchClusters(s.map, {s.part}, templates, params).clusters[0].pick.part, "patch");
}

// Two parts whose templates explain a cluster alike (OFs within
// ambiguity_margin_percent) leave it unassigned: which part it is cannot be
// told, so no pick. A clearly smaller fit, or two templates of one part, do not.
TEST(CoverCheck, TwoPartsThatFitAlikeLeaveTheClusterUnassigned) {
    const SquareScene s;
    MatchingParams params = smallSceneParams();
    const std::vector<Template> alike = {flatTemplate("square", 1, 20),
                                         flatTemplate("tile", 2, 20)};
    const MatchResult m = matchClusters(s.map, {s.part}, alike, params);
    ASSERT_TRUE(m.ok) << m.message;
    EXPECT_FALSE(m.clusters[0].assigned);
    EXPECT_NE(m.clusters[0].reason.find("ambiguous"), std::string::npos) << m.clusters[0].reason;
    EXPECT_TRUE(m.picks.empty());

    const std::vector<Template> smaller = {
        flatTemplate("square", 1, 20), flatTemplate("tile", 2, 18)};  // 20 x 18 of 20 x 20 cells
    const MatchResult clear = matchClusters(s.map, {s.part}, smaller, params);
    ASSERT_TRUE(clear.clusters[0].assigned) << clear.clusters[0].reason;
    EXPECT_EQ(clear.clusters[0].pick.part, "square");

    const std::vector<Template> one_part = {flatTemplate("square", 1, 20),
                                            flatTemplate("square", 2, 20)};
    EXPECT_TRUE(matchClusters(s.map, {s.part}, one_part, params).clusters[0].assigned);

    params.ambiguity_margin_percent = 0.0;  // off: the ranking alone decides
    EXPECT_TRUE(matchClusters(s.map, {s.part}, alike, params).clusters[0].assigned);
}

// A smaller template of another part can fit a face of the cluster more
// tightly (lower EF) than the part's own template fits the whole: the part
// whose candidate explains clearly more of the union (OF by more than
// ambiguity_margin_percent) is the winner, not the lowest EF, and not
// "ambiguous" either.
TEST(CoverCheck, APartThatExplainsClearlyMoreWinsOverATighterSmallerFit) {
    const SquareScene s;
    const Template square = rippled(flatTemplate("square", 1, 20));
    const std::vector<Template> templates = {square, flatTemplate("tile", 2, 15)};
    MatchingParams params = smallSceneParams();
    const MatchResult m = matchClusters(s.map, {s.part}, templates, params);
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    const TemplateScore& own = m.clusters[0].scores[0];
    const TemplateScore& tile = m.clusters[0].scores[1];
    ASSERT_TRUE(own.candidate && tile.candidate);
    EXPECT_GT(own.error_mm, tile.error_mm + params.ef_tie_mm);
    EXPECT_GT(own.overlap_percent, tile.overlap_percent + params.ambiguity_margin_percent);
    EXPECT_EQ(m.clusters[0].pick.part, "square");
    params.ambiguity_margin_percent = 0.0;  // off: the lowest EF alone
    params.max_continued_percent = 100.0;   // (which the square going on past the tile vetoes)
    EXPECT_EQ(matchClusters(s.map, {s.part}, templates, params).clusters[0].pick.part, "tile");
}

// The same rule between two faces of one part (templates scanned with
// another model axis up): the face that explains clearly more wins over a
// tighter fit of a smaller face; two scans of one face are not compared.
TEST(CoverCheck, AFaceThatExplainsClearlyMoreWinsOverATighterSmallerFace) {
    const SquareScene s;
    const Template top = rippled(flatTemplate("block", 1, 20));
    Template side = flatTemplate("block", 2, 15);
    side.T_template_model = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) *
                            Eigen::Isometry3d::Identity();  // scanned with the model's y up
    MatchingParams params = smallSceneParams();
    const MatchResult m = matchClusters(s.map, {s.part}, {top, side}, params);
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_EQ(m.clusters[0].pick.template_index, 0);
    side.T_template_model = Eigen::Isometry3d::Identity();  // one face: the lowest EF
    params.max_continued_percent = 100.0;  // (which the block going on past the side vetoes)
    EXPECT_EQ(matchClusters(s.map, {s.part}, {top, side}, params).clusters[0].pick.template_index,
              1);
}

// The surface going on past the aligned outline at its height: none for the
// part's own template; for a 15-column tile on the square, the square's
// cells 2 and 3 columns past the tile's last; a neighbour against the part
// at another height, or at its height but in no cluster, is no continuation.
TEST(CoverCheck, ContinuedCellsFindTheClusterGoingOnPastTheOutline) {
    SquareScene s;
    auto continued = [&](const std::vector<Eigen::Vector3f>& outline, const CellIndices& cells,
                         int* ring) {
        const ClusterView view = makeClusterView(s.map, cells, MatchingParams{});
        return continuedCells(s.map, view, outline, Eigen::Isometry3d::Identity(), 0.5, ring);
    };
    int ring = 0;
    EXPECT_EQ(continued(s.template_points, s.part, &ring), 0);
    EXPECT_GT(ring, 0);
    std::vector<Eigen::Vector3f> tile;  // the square's first 15 columns
    for (const Eigen::Vector3f& p : s.template_points)
        if (p.x() < (20 + 15) * kCell - 1e-3) tile.push_back(p);
    // Columns 36 and 37 (the tile's last is 34) in the square's 20 rows.
    EXPECT_EQ(continued(tile, s.part, nullptr), 40);

    s.lay(20, 40, 40, 44, 9.0f);  // a taller neighbour against the square, in its cluster
    CellIndices with_neighbour = s.part;
    for (int r = 20; r < 40; ++r)
        for (int c = 40; c < 44; ++c) with_neighbour.push_back(s.map.index(r, c));
    std::sort(with_neighbour.begin(), with_neighbour.end());
    EXPECT_EQ(continued(s.template_points, with_neighbour, nullptr), 0);
    s.lay(20, 40, 40, 44, 5.0f);  // at the square's height: it goes on ...
    EXPECT_EQ(continued(s.template_points, with_neighbour, nullptr), 40);
    EXPECT_EQ(continued(s.template_points, s.part, nullptr), 0);  // ... unless in no cluster
}

// A template that fits a piece of a larger surface is not the part: a lone
// tile template on the square is contradicted and the cluster unassigned;
// with the test off (max_continued_percent 100) the tile is taken.
TEST(CoverCheck, AWinnerWhoseClusterGoesOnPastItsOutlineIsNoPart) {
    const SquareScene s;
    MatchingParams params = smallSceneParams();
    const MatchResult m = matchClusters(s.map, {s.part}, {flatTemplate("tile", 1, 15)}, params);
    EXPECT_FALSE(m.clusters[0].assigned);
    EXPECT_TRUE(m.clusters[0].scores[0].contradicted);
    EXPECT_GT(m.clusters[0].scores[0].continued_percent, params.max_continued_percent);
    EXPECT_NE(m.clusters[0].reason.find("goes on past its outline"), std::string::npos)
        << m.clusters[0].reason;
    EXPECT_TRUE(m.picks.empty());
    // The part's own template: nothing goes on past it.
    const MatchResult own = matchClusters(s.map, {s.part}, {flatTemplate("square", 2, 20)}, params);
    ASSERT_TRUE(own.clusters[0].assigned) << own.clusters[0].reason;
    EXPECT_EQ(own.clusters[0].scores[0].continued_percent, 0.0);
    params.max_continued_percent = 100.0;
    EXPECT_TRUE(
        matchClusters(s.map, {s.part}, {flatTemplate("tile", 1, 15)}, params).clusters[0].assigned);
}

// Two templates of one part made from its model that fit alike yet place the
// model 2 mm apart: the data do not fix the pose, so no pick
// (pose_consensus_mm). Placing it alike, they agree and the part is picked.
TEST(CoverCheck, TemplatesOfAPartThatDisagreeOnThePoseGiveNoPick) {
    const SquareScene s;
    MatchingParams params = smallSceneParams();
    params.ambiguity_margin_percent = 0.0;
    auto fromModel = [](int id, double origin_x_mm) {
        Template t = flatTemplate("square", id, 20);
        t.silhouette = templatePoints(t);  // made from a model: the frames are shared
        t.T_template_model =
            Eigen::Translation3d(5.0 + origin_x_mm, 5.0, 0.0) * Eigen::Isometry3d::Identity();
        return t;
    };
    const std::vector<Template> disagree = {fromModel(1, 0.0), fromModel(2, 2.0)};
    const MatchResult m = matchClusters(s.map, {s.part}, disagree, params);
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_TRUE(m.clusters[0].pose_uncertain);
    EXPECT_NE(m.clusters[0].reason.find("pose uncertain"), std::string::npos)
        << m.clusters[0].reason;
    EXPECT_TRUE(m.picks.empty());

    const std::vector<Template> agree = {fromModel(1, 0.0), fromModel(2, 0.2)};
    const MatchResult a = matchClusters(s.map, {s.part}, agree, params);
    EXPECT_FALSE(a.clusters[0].pose_uncertain) << a.clusters[0].reason;
    EXPECT_EQ(a.picks.size(), 1u);

    params.pose_consensus_mm = 0.0;  // off
    EXPECT_EQ(matchClusters(s.map, {s.part}, disagree, params).picks.size(), 1u);
}

// Crowding: a surface higher than the part's outline close to it (a neighbour
// over or pressed against a flank), as opposed to one that lies clear of it
// or lower.
TEST(CoverCheck, CrowdingCountsHigherSurfacesCloseToTheOutline) {
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    auto crowding = [&](const SquareScene& s, int clearance) {
        const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
        return crowdingCells(s.map, view, s.template_points, I, clearance, 0.5);
    };
    SquareScene taller_near;  // 2 cells of gap, 20 rows x 4 columns at 9 mm
    taller_near.lay(20, 40, 42, 46, 9.0f);
    EXPECT_EQ(crowding(taller_near, 3), 20);  // col 42 only is within 3 cells of col 39
    EXPECT_EQ(crowding(taller_near, 5), 60);  // cols 42-44
    EXPECT_EQ(crowding(taller_near, 2), 0);
    SquareScene lower_touching;  // against the part, but below its top
    lower_touching.lay(20, 40, 40, 46, 4.0f);
    EXPECT_EQ(crowding(lower_touching, 3), 0);
    SquareScene over;  // over a corner: the cover itself is crowding
    over.lay(30, 45, 35, 50, 9.0f);
    const CellIndices seen = visiblePart(over, 30, 45, 35, 50);
    const ClusterView view = makeClusterView(over.map, seen, MatchingParams{});
    EXPECT_GE(crowdingCells(over.map, view, over.template_points, I, 0, 0.5), 50);
}

// Segmentation can give a part's cluster the cells of what lies on it (one
// cluster for two touching parts; restoration handing over the faces of a
// part the filter removed). Such cells are not the part: the aligned
// template does not reach up to them.
TEST(CoverCheck, ACoverInsideThePartsOwnClusterIsStillCover) {
    SquareScene s;
    s.lay(30, 45, 35, 50, 9.0f);  // over the corner, and in the cluster with the part
    CellIndices merged = s.part;
    for (int r = 30; r < 45; ++r)
        for (int c = 40; c < 50; ++c) merged.push_back(s.map.index(r, c));
    EXPECT_EQ(s.check(merged, 0.5).covered_cells, 50);
    const ClusterView view = makeClusterView(s.map, merged, MatchingParams{});
    EXPECT_GE(crowdingCells(s.map, view, s.template_points, Eigen::Isometry3d::Identity(), 0, 0.5),
              50);
    // A taller neighbour touching the flank, in the same cluster: crowding.
    SquareScene beside;
    beside.lay(20, 40, 40, 46, 9.0f);
    CellIndices both = beside.part;
    for (int r = 20; r < 40; ++r)
        for (int c = 40; c < 46; ++c) both.push_back(beside.map.index(r, c));
    const ClusterView both_view = makeClusterView(beside.map, both, MatchingParams{});
    EXPECT_EQ(crowdingCells(beside.map, both_view, beside.template_points,
                            Eigen::Isometry3d::Identity(), 3, 0.5),
              60);  // cols 40-42, the three within reach of the outline
    // A speck of the cluster over the part (an edge artefact) is the part.
    SquareScene speck;
    speck.lay(30, 31, 30, 31, 9.0f);
    EXPECT_EQ(speck.check(speck.part, 0.5).covered_cells, 0);
}

// review_occluded: a cluster segmentation left unselected is matched too and
// becomes a pick (appended, marked reviewed) only if it is in the clear.
TEST(CoverCheck, AReviewedClusterIsPickedOnlyInTheClear) {
    const Template square = flatTemplate("square", 1, 20);
    MatchingParams params = smallSceneParams();
    params.review_occluded = true;
    auto review = [&](const SquareScene& s) {
        UnselectedClusters unselected;
        unselected.cells = {s.part};
        return matchClusters(s.map, {}, {square}, params, unselected);
    };
    SquareScene clear;  // a taller neighbour 6 cells away (the shadow between)
    clear.lay(20, 40, 46, 56, 15.0f);
    const MatchResult m = review(clear);
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_EQ(m.clusters.size(), 1u);
    EXPECT_EQ(m.clusters[0].reviewed, 0);
    EXPECT_EQ(m.clusters[0].crowding_cells, 0);
    ASSERT_EQ(m.picks.size(), 1u);
    EXPECT_EQ(m.picks[0].cluster, 0);
    EXPECT_EQ(m.picks[0].part, "square");

    SquareScene against;  // the same neighbour 1 cell away: it may lean on the part
    against.lay(20, 40, 41, 56, 15.0f);
    EXPECT_TRUE(review(against).picks.empty());
    EXPECT_TRUE(review(against).clusters.empty());

    SquareScene shadowed;  // 25 % of the part unseen
    for (int r = 20; r < 40; ++r) {
        for (int c = 35; c < 40; ++c) shadowed.map.at(r, c) = Point3f{};
    }
    shadowed.part = visiblePart(shadowed, 20, 40, 35, 40);
    params.max_unseen_percent = 30.0;  // a selected cluster would be picked...
    EXPECT_EQ(matchClusters(shadowed.map, {shadowed.part}, {square}, params).picks.size(), 1u);
    EXPECT_TRUE(review(shadowed).picks.empty());  // ...a reviewed one needs more in view
    params.clear_max_unseen_percent = 30.0;
    EXPECT_EQ(review(shadowed).picks.size(), 1u);

    params.review_occluded = false;  // off: unselected clusters are never picked
    EXPECT_TRUE(review(clear).picks.empty());
}

// Dark contact: unseen cells of the part whose dark region reaches a surface
// higher than the part (an overhang hidden in a shadow) count; a dark region
// bordered by the plate or lower surfaces only does not.
TEST(CoverCheck, DarkContactCountsUnseenCellsWhoseShadowReachesAHigherSurface) {
    auto scene = [](float neighbour_z) {
        SquareScene s;
        for (int r = 0; r < 60; ++r) {
            for (int c = 0; c < 60; ++c) {
                if (!s.map.at(r, c).valid())
                    s.map.at(r, c) = {float(c * kCell), float(r * kCell), 0};
            }
        }
        for (int r = 20; r < 40; ++r) {
            for (int c = 37; c < 44; ++c) s.map.at(r, c) = Point3f{};  // shadow: part and gap
        }
        s.lay(20, 40, 44, 50, neighbour_z);
        s.part = visiblePart(s, 20, 40, 37, 40);
        return s;
    };
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    auto dark = [&](const SquareScene& s, int reach) {
        const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
        return darkContactCells(s.map, view, s.template_points, I, reach, 0.5);
    };
    EXPECT_EQ(dark(scene(9.0f), 20), 60);  // the footprint's dark cells: 20 rows x 3 cols
    EXPECT_EQ(dark(scene(3.0f), 20), 0);   // the neighbour is lower than the part
    EXPECT_EQ(dark(scene(9.0f), 2), 60);   // the shadow leaves the window: unknown
    SquareScene lit = scene(9.0f);         // the gap seen: the shadow ends at the plate
    lit.lay(20, 40, 40, 44, 0.0f);
    EXPECT_EQ(dark(lit, 20), 0);
    SquareScene speck = scene(3.0f);  // one outlier high in the gap is no surface
    speck.lay(30, 31, 42, 43, 40.0f);
    EXPECT_EQ(dark(speck, 20), 0);

    // Against the surfaces of identified parts only: the neighbour flagged
    // as one is no cover; leaving the window is no contact either.
    const SquareScene tall = scene(9.0f);
    const ClusterView view = makeClusterView(tall.map, tall.part, MatchingParams{});
    std::vector<uint8_t> identified(tall.map.size(), 0);
    EXPECT_EQ(darkContactCells(tall.map, view, tall.template_points, I, 20, 0.5, &identified), 60);
    EXPECT_EQ(darkContactCells(tall.map, view, tall.template_points, I, 2, 0.5, &identified), 0);
    for (int r = 20; r < 40; ++r)
        for (int c = 44; c < 50; ++c) identified[tall.map.index(r, c)] = 1;
    EXPECT_EQ(darkContactCells(tall.map, view, tall.template_points, I, 20, 0.5, &identified), 0);
}

// A flat top holds x, y and yaw only through the few template points off the
// cluster's footprint; a short coarse ICP could jump centimetres along that
// weak direction (this square, 2 columns shadowed: OF 19 % after the coarse
// stage, no match). The coarse stage keeps a hypothesis' start when its ICP
// made it worse.
// dark_contact_check holds picks to the dark-contact test beyond the joined
// and reviewed ones: a part whose unseen edge lies in a shadow reaching a
// taller neighbour (4 cells away: not crowded) may have that neighbour's
// overhang on it. `unidentified` (the default) withholds it while no match
// identifies the neighbour (the neighbour's aligned model then answers:
// model_cover_check); `all` whatever the neighbour is.
TEST(CoverCheck, DarkContactForEveryPickWithholdsAPartInATallerNeighboursShadow) {
    SquareScene s;  // no plate seen: nothing to hold the template off the dark columns
    for (int r = 20; r < 40; ++r)
        for (int c = 38; c < 40; ++c) s.map.at(r, c) = Point3f{};  // 2 columns of the part
    s.lay(20, 40, 44, 50, 9.0f);
    const CellIndices seen = visiblePart(s, 20, 40, 38, 40);
    const Template square = flatTemplate("square", 1, 20);
    MatchingParams params = smallSceneParams();
    EXPECT_EQ(params.dark_contact_check, "unidentified");
    const MatchResult by_default = matchClusters(s.map, {seen}, {square}, params);
    ASSERT_TRUE(by_default.clusters[0].assigned) << by_default.clusters[0].reason;
    EXPECT_TRUE(by_default.clusters[0].covered);
    EXPECT_NE(by_default.clusters[0].reason.find("no identified part"), std::string::npos)
        << by_default.clusters[0].reason;
    EXPECT_TRUE(by_default.picks.empty());
    params.dark_contact_check = "overruled";
    EXPECT_EQ(matchClusters(s.map, {seen}, {square}, params).picks.size(), 1u);

    // The neighbour identified (a bar of its own template): no unknown
    // surface in the shadow, the square is picked; `all` still withholds it.
    Template bar = flatTemplate("bar", 2, 6);
    for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 6; ++c) bar.map.at(r, c).z = 9.0f;
    CellIndices neighbour;
    for (int r = 20; r < 40; ++r)
        for (int c = 44; c < 50; ++c) neighbour.push_back(s.map.index(r, c));
    params.dark_contact_check = "unidentified";
    const MatchResult known = matchClusters(s.map, {seen, neighbour}, {square, bar}, params);
    ASSERT_TRUE(known.clusters[1].assigned) << known.clusters[1].reason;
    EXPECT_EQ(known.clusters[1].pick.part, "bar");
    EXPECT_FALSE(known.clusters[0].covered) << known.clusters[0].reason;
    params.dark_contact_check = "all";
    const MatchResult all = matchClusters(s.map, {seen, neighbour}, {square, bar}, params);
    EXPECT_TRUE(all.clusters[0].covered);
    EXPECT_GT(all.clusters[0].dark_contact_cells, 0);
}

// A footprint top of rows [r0, r1) x cols [c0, c1), all at height h.
FootprintTop rectangleTop(const RangeMap& map, int r0, int r1, int c0, int c1, double h) {
    std::vector<FootprintTop::Entry> cells;
    for (int r = r0; r < r1; ++r)
        for (int c = c0; c < c1; ++c) cells.emplace_back(map.index(r, c), h);
    return FootprintTop(map.cols(), cells);
}

// Cells of one model's top where another's is higher by the margin: the
// 3 x 3 cells of overlap, the square's outline row among them.
TEST(CoverCheck, ModelOverCellsCountsAnotherModelHigherOverTheSilhouette) {
    const RangeMap map(20, 20);
    auto top = [&](int r0, int r1, int c0, int c1, double h) {
        return rectangleTop(map, r0, r1, c0, c1, h);
    };
    const FootprintTop part = top(5, 15, 5, 15, 5.0);
    const FootprintTop other = top(12, 18, 10, 13, 9.0);
    EXPECT_EQ(modelOverCells(part, other, 0.5), 9);                     // rows 12-14 x cols 10-12
    EXPECT_EQ(modelOverCells(other, part, 0.5), 0);                     // the square lies lower
    EXPECT_EQ(modelOverCells(part, top(12, 18, 10, 13, 5.3), 0.5), 0);  // within the margin
}

// A higher model beside the part, not over it: straight down it covers no
// cell, but the part's unseen cells within reach of it count (the posed
// outlines are a cell or so off where a shadow hides the overhang); seen
// cells do not, nor a model within the margin.
TEST(CoverCheck, AnUnseenCellBesideAHigherModelCountsAsUnderIt) {
    RangeMap map(20, 20);  // no data anywhere
    auto top = [&](int r0, int r1, int c0, int c1, double h) {
        return rectangleTop(map, r0, r1, c0, c1, h);
    };
    const FootprintTop part = top(5, 15, 5, 15, 5.0);
    const FootprintTop beside = top(5, 15, 15, 19, 9.0);  // from column 15 on
    EXPECT_EQ(modelOverCells(part, beside, 0.5), 0);
    EXPECT_EQ(modelNearOverUnseenCells(map, part, beside, 0, 0.5), 0);
    EXPECT_EQ(modelNearOverUnseenCells(map, part, beside, 1, 0.5), 10);  // column 14
    EXPECT_EQ(modelNearOverUnseenCells(map, part, beside, 2, 0.5), 20);  // columns 13-14
    EXPECT_EQ(modelNearOverUnseenCells(map, part, top(5, 15, 15, 19, 5.3), 1, 0.5), 0);
    for (int r = 5; r < 10; ++r) map.at(r, 14).z = 5.0f;  // seen: the scan shows them
    EXPECT_EQ(modelNearOverUnseenCells(map, part, beside, 1, 0.5), 5);
}

// The same reach against every cell of the part, seen or not
// (modelNearOverCells, crowding_check unidentified): a higher model pressed
// against the part's last column counts there at reach 1; one a column
// farther off only at reach 2; a model within the margin never.
TEST(CoverCheck, AHigherModelWithinReachOfThePartCountsSeenOrNot) {
    SquareScene s;  // the part seen everywhere
    auto top = [&](int r0, int r1, int c0, int c1, double h) {
        return rectangleTop(s.map, r0, r1, c0, c1, h);
    };
    const FootprintTop part = top(20, 40, 20, 40, 5.0);
    EXPECT_EQ(modelNearOverCells(s.map, part, top(20, 40, 40, 44, 9.0), 0, 0.5), 0);
    EXPECT_EQ(modelNearOverCells(s.map, part, top(20, 40, 40, 44, 9.0), 1, 0.5), 20);
    EXPECT_EQ(modelNearOverCells(s.map, part, top(20, 40, 41, 44, 9.0), 1, 0.5), 0);
    EXPECT_EQ(modelNearOverCells(s.map, part, top(20, 40, 41, 44, 9.0), 2, 0.5), 20);
    EXPECT_EQ(modelNearOverCells(s.map, part, top(20, 40, 40, 44, 5.3), 1, 0.5), 0);
    EXPECT_EQ(modelNearOverUnseenCells(s.map, part, top(20, 40, 40, 44, 9.0), 1, 0.5), 0);
}

// crowding_check unidentified (the default): a taller bar a column beside
// the square crowds it (crowdingCells: within clearance_cells), and `all`
// withholds it.
// Identified (a template of its own), the bar's model holds those cells and
// keeps 2 cells from the square's: the square is picked. Pressed against
// it, the bar's model comes within a cell: withheld again. Unidentified (no
// bar template), the bar's cells crowd the square as under `all`.
TEST(CoverCheck, AnIdentifiedNeighbourCrowdsAPickOnlyWithinACellOfItsModel) {
    const Template square = flatTemplate("square", 1, 20);
    Template bar = flatTemplate("bar", 2, 4);
    for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 4; ++c) bar.map.at(r, c).z = 9.0f;
    auto scene = [](int bar_col) {
        SquareScene s;
        s.lay(20, 40, bar_col, bar_col + 4, 9.0f);
        CellIndices neighbour;
        for (int r = 20; r < 40; ++r)
            for (int c = bar_col; c < bar_col + 4; ++c) neighbour.push_back(s.map.index(r, c));
        return std::make_pair(s, neighbour);
    };
    MatchingParams params = smallSceneParams();
    EXPECT_EQ(params.crowding_check, "unidentified");
    params.crowding_check = "all";
    const auto [apart, apart_bar] = scene(41);  // column 40 between them
    const MatchResult all =
        matchClusters(apart.map, {apart.part, apart_bar}, {square, bar}, params);
    ASSERT_TRUE(all.clusters[0].assigned) << all.clusters[0].reason;
    EXPECT_TRUE(all.clusters[0].covered);
    EXPECT_GT(all.clusters[0].crowding_cells, 0);

    params.crowding_check = "unidentified";
    const MatchResult known =
        matchClusters(apart.map, {apart.part, apart_bar}, {square, bar}, params);
    ASSERT_TRUE(known.clusters[0].assigned) << known.clusters[0].reason;
    ASSERT_TRUE(known.clusters[1].assigned) << known.clusters[1].reason;
    EXPECT_FALSE(known.clusters[0].covered) << known.clusters[0].reason;
    EXPECT_EQ(known.clusters[0].crowding_cells, 0);

    const auto [pressed, pressed_bar] = scene(40);
    const MatchResult close =
        matchClusters(pressed.map, {pressed.part, pressed_bar}, {square, bar}, params);
    ASSERT_TRUE(close.clusters[1].assigned) << close.clusters[1].reason;
    EXPECT_TRUE(close.clusters[0].covered);
    EXPECT_NE(close.clusters[0].reason.find("within 1 cell"), std::string::npos)
        << close.clusters[0].reason;

    const MatchResult unknown = matchClusters(apart.map, {apart.part, apart_bar}, {square}, params);
    ASSERT_TRUE(unknown.clusters[0].assigned) << unknown.clusters[0].reason;
    EXPECT_TRUE(unknown.clusters[0].covered);
    EXPECT_GT(unknown.clusters[0].crowding_cells, 0);
}

// withholdUnderModels with a higher model a column apart from the part, its
// box apart from the part's: within the reach it withholds the pick (the
// part's last column, 10 unseen cells), with none it does not.
TEST(CoverCheck, AHigherModelAColumnApartWithholdsAnUnseenPick) {
    const RangeMap map(20, 20);  // no data anywhere
    auto model = [&](int cluster, const std::string& part, int c0, int c1, double h) {
        PosedModel m;
        m.cluster = cluster;
        m.part = part;
        m.centre = Eigen::Vector3d(c0, 0, 0);
        m.top = rectangleTop(map, 5, 15, c0, c1, h);
        m.box = m.top.box();
        return m;
    };
    const std::vector<PosedModel> models = {model(0, "disc", 5, 15, 5.0),
                                            model(1, "box", 16, 19, 9.0)};
    auto withheldAt = [&](int reach) {
        std::vector<ClusterMatch> clusters(2);
        for (ClusterMatch& c : clusters) c.assigned = true, c.covered = c.at_edge = false;
        MatchingParams params;
        params.model_cover_unseen_reach_cells = reach;
        withholdUnderModels(map, models, clusters, params);
        EXPECT_FALSE(clusters[1].covered);  // the higher one
        return clusters[0].covered;
    };
    EXPECT_FALSE(withheldAt(0));
    EXPECT_FALSE(withheldAt(1));  // column 15 between: nothing within 1
    EXPECT_TRUE(withheldAt(2));
}

// A footprint's cells keep their highest height; cells outside it, before
// it or below index 0 are not found; iteration meets each cell once, in the
// order first met.
TEST(CoverCheck, AFootprintTopKeepsEachCellsHighestHeight) {
    const RangeMap map(10, 10);
    const FootprintTop top(map.cols(), {{map.index(4, 6), 2.0},
                                        {map.index(2, 3), 1.0},
                                        {map.index(4, 6), 3.0},
                                        {map.index(4, 6), 2.5}});
    ASSERT_EQ(top.size(), 2u);
    EXPECT_EQ(top.begin()->first, map.index(4, 6));
    EXPECT_EQ(top.find(map.index(4, 6))->second, 3.0);
    EXPECT_EQ(top.find(map.index(2, 3))->second, 1.0);
    EXPECT_EQ(top.count(map.index(2, 6)), 0u);  // in the extent, not in the footprint
    EXPECT_EQ(top.count(map.index(9, 9)), 0u);
    EXPECT_EQ(top.count(-1), 0u);
    const CellBox box = top.box();  // rows 2-4, cols 3-6
    EXPECT_EQ(box.row_min, 2);
    EXPECT_EQ(box.row_max, 4);
    EXPECT_EQ(box.col_min, 3);
    EXPECT_EQ(box.col_max, 6);
    EXPECT_TRUE(FootprintTop().box().empty());
    EXPECT_TRUE(FootprintTop().empty());
    EXPECT_EQ(FootprintTop().count(0), 0u);
}

// A lid beside the square overhangs its last 3 columns, which lie in the
// lid's shadow: the scan shows neither there, so neither the cover test nor
// the crowding test sees the overhang. The lid's model (its silhouette, from
// col 37) does: the square is not picked under model_cover_check. (The
// crowding test by the models, crowding_check unidentified, sees it too;
// here it is the raw scene's.)
TEST(CoverCheck, AnotherPartsModelOverThePartWithholdsIt) {
    SquareScene s;
    for (int r = 20; r < 40; ++r)
        for (int c = 37; c < 44; ++c) s.map.at(r, c) = Point3f{};  // the lid's shadow
    s.lay(20, 40, 44, 50, 9.0f);                                   // the lid's seen top
    CellIndices lid_cells;
    for (int r = 20; r < 40; ++r)
        for (int c = 44; c < 50; ++c) lid_cells.push_back(s.map.index(r, c));
    Template lid = flatTemplate("lid", 2, 6);
    for (Eigen::Vector3f& p : lid.points) p.z() = 9.0f;
    for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 6; ++c) lid.map.at(r, c).z = 9.0f;
    for (int r = 0; r < 20; ++r)
        for (int c = -7; c < 6; ++c) lid.silhouette.emplace_back(c * kCell, r * kCell, 9.0f);
    const std::vector<Template> templates = {flatTemplate("square", 1, 20), lid};
    const CellIndices seen = visiblePart(s, 20, 40, 37, 40);
    MatchingParams params = smallSceneParams();
    params.crowding_check = "all";
    params.model_cover_check = false;
    const MatchResult off = matchClusters(s.map, {seen, lid_cells}, templates, params);
    ASSERT_TRUE(off.clusters[0].assigned) << off.clusters[0].reason;
    ASSERT_TRUE(off.clusters[1].assigned) << off.clusters[1].reason;
    EXPECT_EQ(off.picks.size(), 2u) << off.clusters[0].reason;
    params.model_cover_check = true;
    const MatchResult on = matchClusters(s.map, {seen, lid_cells}, templates, params);
    EXPECT_TRUE(on.clusters[0].covered);
    EXPECT_NE(on.clusters[0].reason.find("model of the lid"), std::string::npos)
        << on.clusters[0].reason;
    ASSERT_EQ(on.picks.size(), 1u);
    EXPECT_EQ(on.picks[0].part, "lid");
}

TEST(CoverCheck, AFlatPartWithAShadowedEdgeIsStillAligned) {
    for (const int cut : {20, 38}) {  // 2 columns unseen on either side
        SquareScene s;
        for (int r = 20; r < 40; ++r) {
            for (int c = cut; c < cut + 2; ++c) s.map.at(r, c) = Point3f{};
        }
        const CellIndices seen = visiblePart(s, 20, 40, cut, cut + 2);
        const MatchResult m =
            matchClusters(s.map, {seen}, {flatTemplate("square", 1, 20)}, smallSceneParams());
        ASSERT_TRUE(m.clusters[0].assigned) << cut << ": " << m.clusters[0].reason;
        const Eigen::Vector3d t = m.clusters[0].pick.T_world_part.translation();
        EXPECT_NEAR(t.y(), 10.0, 0.1) << cut;  // the template's origin at row 20
        // Along x the seen cells fix the far edge only: the template may lie
        // over the unseen columns by up to 2 columns (1 mm) at OF 90 %.
        EXPECT_NEAR(t.x(), cut == 20 ? 10.5 : 9.5, 0.6) << cut;
        EXPECT_GE(m.clusters[0].pick.overlap_percent, 89.9) << cut;
    }
}

// crowding_check all (default): a selected cluster with a taller neighbour
// pressed against its flank is not picked either; overruled: only joined and
// reviewed matches are held to it.
TEST(CoverCheck, ACrowdedPartIsNotPicked) {
    SquareScene s;
    s.lay(20, 40, 41, 56, 15.0f);  // 1 cell beside the part, 10 mm taller
    const Template square = flatTemplate("square", 1, 20);
    MatchingParams params = smallSceneParams();
    const MatchResult all = matchClusters(s.map, {s.part}, {square}, params);
    ASSERT_TRUE(all.clusters[0].assigned) << all.clusters[0].reason;
    EXPECT_TRUE(all.clusters[0].covered);
    EXPECT_GT(all.clusters[0].crowding_cells, 0);
    EXPECT_EQ(all.clusters[0].pick.covered_cells, 0);  // the cover test alone sees nothing
    EXPECT_TRUE(all.picks.empty());
    params.crowding_check = "overruled";
    EXPECT_EQ(matchClusters(s.map, {s.part}, {square}, params).picks.size(), 1u);
}

// The square as a 5 mm tall block: its top (the template points) and the
// rest of its surface (flanks and underside) sampled 2 cells apart.
std::vector<Eigen::Vector3f> blockBody() {
    std::vector<Eigen::Vector3f> body;
    const float lo = 20 * kCell, hi = 39 * kCell;
    for (float a = lo; a <= hi + 1e-3f; a += 2 * kCell) {
        for (float b = lo; b <= hi + 1e-3f; b += 2 * kCell) body.emplace_back(a, b, 0.0f);
        for (float z = 0.0f; z <= 4.5f + 1e-3f; z += 2 * kCell) {
            body.emplace_back(a, lo, z), body.emplace_back(a, hi, z);
            body.emplace_back(lo, a, z), body.emplace_back(hi, a, z);
        }
    }
    return body;
}

// Tipped off the rest its top was taken in, a part's lower body reaches out
// past that top seen from above: the outline takes it in, with no hole
// between; at the rest, turned about the vertical or tipped too little to
// move the body 3 cells, the outline is the top alone.
TEST(CoverCheck, TheOutlineOfATippedPartTakesInItsLowerBody) {
    const SquareScene s;
    const ClusterView view = makeClusterView(s.map, s.part, MatchingParams{});
    ASSERT_TRUE(view.ok);
    const std::vector<Eigen::Vector3f> body = blockBody();
    const PartOutline outline(s.template_points, &body, 5.0);
    const Eigen::Vector3d centre(14.75, 14.75, 5.0);  // the top's middle
    auto about = [&](const Eigen::Vector3d& axis, double deg) {
        return Eigen::Isometry3d(Eigen::Translation3d(centre) *
                                 Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()) *
                                 Eigen::Translation3d(-centre));
    };
    auto same = [&](const Eigen::Isometry3d& T) {
        const FootprintTop a = outlineTop(s.map, view.projection, outline, T);
        const FootprintTop b = templateTop(s.map, view.projection, s.template_points, T);
        if (a.size() != b.size()) return false;
        for (const auto& [i, h] : b) {
            const auto it = a.find(i);
            if (it == a.end() || it->second != h) return false;
        }
        return true;
    };
    EXPECT_TRUE(same(Eigen::Isometry3d::Identity()));
    EXPECT_TRUE(same(about(Eigen::Vector3d::UnitZ(), 30.0)));
    EXPECT_TRUE(same(about(Eigen::Vector3d::UnitY(), 5.0)));  // the underside 0.9 cells out

    // 40° about y: the top's low-x edge rises, and the flank under it and
    // the underside reach 5 sin 40° = 3.2 mm (6 cells) past it, lower.
    const Eigen::Isometry3d tipped = about(Eigen::Vector3d::UnitY(), 40.0);
    const FootprintTop top = templateTop(s.map, view.projection, s.template_points, tipped);
    const FootprintTop whole = outlineTop(s.map, view.projection, outline, tipped);
    const CellBox t = top.box(), w = whole.box();
    EXPECT_LE(w.col_min, t.col_min - 5);
    EXPECT_EQ(w.col_max, t.col_max);
    for (int r = t.row_min + 1; r < t.row_max; ++r) {
        const auto edge = top.find(s.map.index(r, t.col_min));
        ASSERT_NE(edge, top.end());
        for (int c = w.col_min + 1; c < t.col_min; ++c) {
            const auto it = whole.find(s.map.index(r, c));
            ASSERT_NE(it, whole.end()) << "row " << r << " col " << c;
            EXPECT_LT(it->second, edge->second) << "row " << r << " col " << c;
        }
    }
    // For the cover test, one cell more past the outermost samples.
    const FootprintTop spread = outlineTop(s.map, view.projection, outline, tipped, nullptr, true);
    EXPECT_EQ(spread.box().col_min, w.col_min - 1);
    EXPECT_GT(spread.size(), whole.size());
}

// The square with a ridge at 8 mm across rows [34, 38) (camera_ridge) or
// columns [24, 28) (laser ridge): its silhouette, and the scene as the
// sensor saw it, less the rows or columns hide() takes out.
struct RidgeScene {
    SquareScene s;
    std::vector<Eigen::Vector3f> silhouette;
    bool along_rows;
    explicit RidgeScene(bool camera_ridge) : along_rows(camera_ridge) {
        for (int r = 20; r < 40; ++r) {
            for (int c = 20; c < 40; ++c) {
                const int k = along_rows ? r : c;
                const bool ridge = along_rows ? (k >= 34 && k < 38) : (k >= 24 && k < 28);
                const float z = ridge ? 8.0f : 5.0f;
                s.map.at(r, c).z = z;
                silhouette.emplace_back(c * kCell, r * kCell, z);
            }
        }
    }
    void hide(int from, int to) {  // rows (camera ridge) or columns [from, to) missing
        for (int r = 20; r < 40; ++r)
            for (int c = 20; c < 40; ++c)
                if ((along_rows ? r : c) >= from && (along_rows ? r : c) < to)
                    s.map.at(r, c) = Point3f{};
    }
    CoverCheck check(const MatchingParams& params) const {
        const ClusterView view = makeClusterView(s.map, s.part, params);
        EXPECT_TRUE(view.ok);
        return checkCover(s.map, view, silhouette, Eigen::Isometry3d::Identity(), 1.0, silhouette);
    }
};

// y = row * 0.5 mm, so the camera at 45° from +y loses the 3 mm behind the
// 3 mm ridge: rows 29-33 (8 > 5 + 0.5 (34 - row)). Those unseen cells are
// the part's own shadow, not counted; from -y, or unmodelled, they are; an
// unseen patch nothing of the part hides is counted either way.
TEST(CoverCheck, ThePartsOwnCameraShadowIsNotCountedUnseen) {
    RidgeScene ridge(true);
    ridge.hide(29, 34);
    MatchingParams params;
    params.shadow_laser_height_mm = 0.0;
    const CoverCheck modelled = ridge.check(params);
    EXPECT_EQ(modelled.silhouette_cells, 18 * 18);
    EXPECT_EQ(modelled.silhouette_unseen_cells, 0);
    EXPECT_EQ(modelled.unseen_cells, 0);  // the footprint's (here the same points)
    params.shadow_camera_angle_deg = 0.0;
    const CoverCheck unmodelled = ridge.check(params);
    EXPECT_EQ(unmodelled.silhouette_unseen_cells, 5 * 18);
    EXPECT_EQ(unmodelled.unseen_cells, 5 * 20);
    params.shadow_camera_angle_deg = 45.0;
    params.shadow_camera_side = "-y";
    EXPECT_EQ(ridge.check(params).silhouette_unseen_cells, 5 * 18);
    params.shadow_camera_side = "+y";
    ridge.hide(22, 24);  // in front of the ridge: the camera would see it
    const CoverCheck patch = ridge.check(params);
    EXPECT_EQ(patch.silhouette_unseen_cells, 2 * 18);
    EXPECT_EQ(patch.unseen_cells, 2 * 20);
}

// x = col * 0.5 mm; the laser fan from x = 0, 20 mm up, lights a cell at x
// over a ridge at x <= 13.5 mm only if 8 < 5 + (20 - 5) / x * (x - 13.5):
// columns 28-33 are dark, 34 is lit.
TEST(CoverCheck, ThePartsOwnLaserShadowIsNotCountedUnseen) {
    RidgeScene ridge(false);
    MatchingParams params;
    params.shadow_laser_x_mm = 0.0;
    params.shadow_laser_height_mm = 20.0;
    const ClusterView view = makeClusterView(ridge.s.map, ridge.s.part, params);
    ASSERT_TRUE(view.ok);
    const FootprintTop top =
        templateTop(ridge.s.map, view.projection, ridge.silhouette, Eigen::Isometry3d::Identity());
    for (int c = 28; c < 34; ++c)
        EXPECT_TRUE(selfShadowed(ridge.s.map, view, top, ridge.s.map.index(30, c))) << c;
    for (int c : {21, 22, 23, 26, 34, 36, 38})
        EXPECT_FALSE(selfShadowed(ridge.s.map, view, top, ridge.s.map.index(30, c))) << c;
    ridge.hide(28, 34);
    EXPECT_EQ(ridge.check(params).silhouette_unseen_cells, 0);
    params.shadow_laser_height_mm = 0.0;
    EXPECT_EQ(ridge.check(params).silhouette_unseen_cells, 6 * 18);
}

}  // namespace
}  // namespace pickcell
