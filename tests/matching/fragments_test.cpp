// Fragments and neighbours (matching/match.h): a part split by its own step is
// matched as one cluster, whether its pieces lie under one another or side by
// side; a part lying on or beside another is not joined to it; a piece of a
// matched part found under another cluster makes the part covered.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "matching/match.h"

namespace pickcell {
namespace {

constexpr double kCell = 0.5;  // mm per cell, both axes
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A step block, 20 rows x 30 cols of cells: a base 3 mm high (cols before the
// shadow), a column the sensor cannot see (the step's shadow, default col 20)
// and a bar 12 mm high (the cols after it). Segmentation splits it into bar
// and base.
float stepHeight(int col, int shadow = 20) {
    return col < shadow ? 3.0f : col == shadow ? kNaN : 12.0f;
}

// A template of rows x cols cells, flat along the rows: height(col) high.
template <class Height>
Template profileTemplate(const char* part, int id, int rows, int cols, Height height) {
    Template t;
    t.part = part;
    t.id = id;
    t.map = RangeMap(rows, cols);
    t.map.grid = {0.0, kCell, 0.0, kCell};
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c)
            t.map.at(r, c) = {float(c * kCell), float(r * kCell), height(c)};
    }
    return t;
}

Template stepTemplate(int shadow = 20) {
    return profileTemplate("step", 1, 20, 30, [shadow](int c) { return stepHeight(c, shadow); });
}

// A flat square template, n x n cells, z high.
Template squareTemplate(const char* part, int id, int n, float z) {
    return profileTemplate(part, id, n, n, [z](int) { return z; });
}

// An 80 x 80 plate (z 0) holding objects drawn into it cell by cell.
struct PlateScene {
    RangeMap map{80, 80};
    PlateScene() {
        for (int r = 0; r < 80; ++r) {
            for (int c = 0; c < 80; ++c) set(r, c, 0.0f);
        }
    }
    void set(int r, int c, float z) { map.at(r, c) = {float(c * kCell), float(r * kCell), z}; }
    // Cells of rows [r0, r1) x cols [c0, c1) whose height is z.
    CellIndices cellsAt(int r0, int r1, int c0, int c1, float z) const {
        CellIndices out;
        for (int r = r0; r < r1; ++r) {
            for (int c = c0; c < c1; ++c) {
                if (map.at(r, c).z == z) out.push_back(map.index(r, c));
            }
        }
        return out;
    }
};

// The step block at rows [20, 40), cols [20, 50): the template shifted by (10, 10) mm.
PlateScene stepScene(int shadow = 20) {
    PlateScene s;
    for (int r = 0; r < 20; ++r) {
        for (int c = 0; c < 30; ++c) s.set(20 + r, 20 + c, stepHeight(c, shadow));
    }
    return s;
}

// One thread, no edge margin (small scenes).
MatchingParams smallSceneParams() {
    MatchingParams params;
    params.threads = 1;
    params.edge_margin_cells = 0;
    params.join_fragments = true;
    return params;
}

// Unselected clusters with the fragments of each matched cluster (and its
// shared fragments: under it and under others too).
UnselectedClusters unselectedClusters(std::vector<CellIndices> cells,
                                      std::vector<std::vector<int>> fragments_of,
                                      std::vector<std::vector<int>> shared_fragments_of = {}) {
    UnselectedClusters u;
    u.cells = std::move(cells);
    u.fragments_of = std::move(fragments_of);
    u.shared_fragments_of = std::move(shared_fragments_of);
    return u;
}

double translationError(const Pick& p, const Eigen::Vector3d& truth) {
    return (p.T_world_part.translation() - truth).norm();
}

TEST(Fragments, ThePiecesOfOnePartAreMatchedAsOne) {
    const PlateScene s = stepScene();
    const CellIndices bar = s.cellsAt(20, 40, 41, 50, 12.0f);
    const CellIndices base = s.cellsAt(20, 40, 20, 40, 3.0f);
    ASSERT_EQ(bar.size(), 180u);
    ASSERT_EQ(base.size(), 400u);
    const UnselectedClusters unselected = unselectedClusters({base}, {{0}});
    const MatchResult m =
        matchClusters(s.map, {bar}, {stepTemplate()}, smallSceneParams(), unselected);
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_TRUE(m.clusters[0].joined_fragments);
    EXPECT_FALSE(m.clusters[0].covered);
    EXPECT_LT(translationError(m.picks[0], {10.0, 10.0, 0.0}), 0.05);
    EXPECT_GT(m.picks[0].overlap_percent, 95.0);

    MatchingParams alone = smallSceneParams();
    alone.join_fragments = false;
    const MatchResult a = matchClusters(s.map, {bar}, {stepTemplate()}, alone, unselected);
    ASSERT_TRUE(a.ok);
    EXPECT_FALSE(a.clusters[0].joined_fragments);
}

// A small square lies on a large one: the large one is under the small one
// only (a fragment of it), but neither template explains both pieces.
TEST(Fragments, APartLyingOnAnotherIsNotJoinedToIt) {
    PlateScene s;
    for (int r = 10; r < 50; ++r) {
        for (int c = 10; c < 50; ++c) s.set(r, c, 5.0f);  // large: 40 x 40 cells, 5 mm
    }
    for (int r = 20; r < 34; ++r) {
        for (int c = 20; c < 34; ++c) s.set(r, c, 6.5f);  // small: 14 x 14 cells, 1.5 mm on it
    }
    const CellIndices small = s.cellsAt(20, 34, 20, 34, 6.5f);
    const CellIndices large = s.cellsAt(10, 50, 10, 50, 5.0f);
    const std::vector<Template> templates = {squareTemplate("small", 1, 14, 1.5f),
                                             squareTemplate("large", 2, 40, 5.0f)};
    const MatchResult m = matchClusters(s.map, {small}, templates, smallSceneParams(),
                                        unselectedClusters({large}, {{0}}));
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_FALSE(m.clusters[0].joined_fragments);
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_EQ(m.picks[0].part, "small");
    EXPECT_LT(translationError(m.picks[0], {10.0, 10.0, 5.0}), 0.05);
    // It is the piece test that keeps them apart: the large template fits the
    // union within max_error_mm (the small part is thin), so without the test
    // the union is taken as the large part.
    MatchingParams no_test = smallSceneParams();
    no_test.fragment_explained_percent = 0.0;
    const MatchResult joined =
        matchClusters(s.map, {small}, templates, no_test, unselectedClusters({large}, {{0}}));
    EXPECT_TRUE(joined.clusters[0].joined_fragments);
}

// Segmentation found the step block's base in two pieces: the near one under
// the bar only (a fragment), the far one under another cluster (not drawn:
// all that matters is that it is no fragment of the bar). The joined match
// explains the far piece too: a piece of the part lies under something else,
// the part is covered. The piece is the part's all the same: it joins the
// match (the part is one cluster).
TEST(Fragments, APieceUnderAnotherClusterMeansCovered) {
    const PlateScene s = stepScene();
    const CellIndices bar = s.cellsAt(20, 40, 41, 50, 12.0f);
    const CellIndices near_piece = s.cellsAt(20, 40, 24, 40, 3.0f);
    const CellIndices far_piece = s.cellsAt(20, 40, 20, 24, 3.0f);
    const std::vector<Template> templates = {stepTemplate()};
    const MatchResult alone = matchClusters(s.map, {bar}, templates, smallSceneParams(),
                                            unselectedClusters({near_piece}, {{0}}));
    ASSERT_EQ(alone.picks.size(), 1u) << alone.clusters[0].reason;
    EXPECT_TRUE(alone.clusters[0].joined_fragments);

    const MatchResult m = matchClusters(s.map, {bar}, templates, smallSceneParams(),
                                        unselectedClusters({near_piece, far_piece}, {{0}}));
    ASSERT_TRUE(m.ok) << m.message;
    EXPECT_TRUE(m.clusters[0].assigned);
    EXPECT_TRUE(m.clusters[0].covered);
    EXPECT_EQ(m.clusters[0].hidden_piece, 1);
    EXPECT_EQ(m.clusters[0].joined_unselected, std::vector<int>{1});
    EXPECT_NE(m.clusters[0].reason.find("lies under another cluster"), std::string::npos)
        << m.clusters[0].reason;
    EXPECT_TRUE(m.picks.empty());
}

// A piece that two matches hold stays apart: two clusters of the bar (as
// when pieces of one part are matched separately) both join the near piece
// and both find the far piece under them; it is neither's own, so neither
// joins it, and both stay covered by it.
TEST(Fragments, AHiddenPieceTwoMatchesHoldJoinsNeither) {
    const PlateScene s = stepScene();
    const CellIndices bar = s.cellsAt(20, 40, 41, 50, 12.0f);
    const CellIndices near_piece = s.cellsAt(20, 40, 24, 40, 3.0f);
    const CellIndices far_piece = s.cellsAt(20, 40, 20, 24, 3.0f);
    const MatchResult one = matchClusters(s.map, {bar}, {stepTemplate()}, smallSceneParams(),
                                          unselectedClusters({near_piece, far_piece}, {{0}}));
    ASSERT_TRUE(one.clusters[0].assigned) << one.clusters[0].reason;
    EXPECT_EQ(one.clusters[0].joined_unselected, std::vector<int>{1});  // one holder: joined

    const MatchResult two =
        matchClusters(s.map, {bar, bar}, {stepTemplate()}, smallSceneParams(),
                      unselectedClusters({near_piece, far_piece}, {{0}, {0}}));
    for (int c : {0, 1}) {
        const ClusterMatch& m = two.clusters[static_cast<std::size_t>(c)];
        ASSERT_TRUE(m.assigned) << c << ": " << m.reason;
        EXPECT_TRUE(m.joined_fragments) << c;
        EXPECT_EQ(m.hidden_piece, 1) << c;
        EXPECT_TRUE(m.joined_unselected.empty()) << c;
        EXPECT_TRUE(m.covered) << c;
    }
    EXPECT_TRUE(two.picks.empty());
}

// The bar split in two selected clusters (its last rows a strip too small to
// identify, which the bar's winner takes as a piece), and the far piece of
// the base under both: the part's own lower piece, joined and picked. Under
// a cluster of another part too, or with nothing known over it, it is a
// piece under another cluster: covered.
TEST(Fragments, APieceUnderOnlyThePartsOwnClustersIsJoined) {
    const PlateScene s = stepScene();
    const CellIndices bar = s.cellsAt(20, 37, 41, 50, 12.0f);
    const CellIndices strip = s.cellsAt(37, 40, 41, 50, 12.0f);
    const CellIndices near_piece = s.cellsAt(20, 40, 24, 40, 3.0f);
    const CellIndices far_piece = s.cellsAt(20, 40, 20, 24, 3.0f);
    const std::vector<Template> templates = {stepTemplate()};
    UnselectedClusters u = unselectedClusters({near_piece, far_piece}, {{0}, {}});
    u.over_selected = {{0}, {0, 1}};
    u.over_unselected = {{}, {}};
    const MatchResult m = matchClusters(s.map, {bar, strip}, templates, smallSceneParams(), u);
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_EQ(m.clusters[0].joined_clusters, std::vector<int>{1});
    EXPECT_EQ(m.clusters[0].joined_unselected, std::vector<int>{1});
    EXPECT_EQ(m.clusters[0].hidden_piece, -1);
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_LT(translationError(m.picks[0], {10, 10, 0}), 0.2);

    UnselectedClusters beside = u;
    beside.over_selected[1] = {0, 1, 2};  // a third cluster, another part's
    const MatchResult other = matchClusters(s.map, {bar, strip, s.cellsAt(50, 60, 50, 60, 0.0f)},
                                            templates, smallSceneParams(), beside);
    ASSERT_TRUE(other.clusters[0].assigned) << other.clusters[0].reason;
    EXPECT_EQ(other.clusters[0].hidden_piece, 1);
    EXPECT_TRUE(other.clusters[0].covered);
    EXPECT_TRUE(other.picks.empty());

    UnselectedClusters unknown = u;
    unknown.over_selected.clear();
    unknown.over_unselected.clear();
    const MatchResult hidden =
        matchClusters(s.map, {bar, strip}, templates, smallSceneParams(), unknown);
    EXPECT_EQ(hidden.clusters[0].hidden_piece, 1);
    EXPECT_TRUE(hidden.picks.empty());
}

// The same far piece, but segmentation says it lies under the bar too (and
// under a neighbour beside it: a shared fragment). The union with both
// pieces is explained whole: one part, nothing hidden, picked. A shared
// cluster that is another part (a square beside the base) is not joined;
// the bar still joins its own fragment.
TEST(Fragments, ASharedFragmentTheWinnerExplainsIsJoined) {
    PlateScene s = stepScene();
    const CellIndices bar = s.cellsAt(20, 40, 41, 50, 12.0f);
    const CellIndices near_piece = s.cellsAt(20, 40, 24, 40, 3.0f);
    const CellIndices far_piece = s.cellsAt(20, 40, 20, 24, 3.0f);
    const std::vector<Template> templates = {stepTemplate()};
    const MatchResult m = matchClusters(s.map, {bar}, templates, smallSceneParams(),
                                        unselectedClusters({near_piece, far_piece}, {{0}}, {{1}}));
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_TRUE(m.clusters[0].joined_fragments);
    EXPECT_EQ(m.clusters[0].joined_unselected, std::vector<int>{1});
    EXPECT_EQ(m.clusters[0].hidden_piece, -1);
    EXPECT_LT(translationError(m.picks[0], {10, 10, 0}), 0.2);

    for (int r = 45; r < 55; ++r) {
        for (int c = 20; c < 30; ++c) s.set(r, c, 6.0f);
    }
    const CellIndices square = s.cellsAt(45, 55, 20, 30, 6.0f);
    const CellIndices base = s.cellsAt(20, 40, 20, 40, 3.0f);
    const MatchResult other = matchClusters(s.map, {bar}, templates, smallSceneParams(),
                                            unselectedClusters({base, square}, {{0}}, {{1}}));
    ASSERT_TRUE(other.clusters[0].assigned) << other.clusters[0].reason;
    EXPECT_TRUE(other.clusters[0].joined_fragments);
    EXPECT_TRUE(other.clusters[0].joined_unselected.empty());
    EXPECT_EQ(other.picks.size(), 1u) << other.clusters[0].reason;
}

// A reviewed cluster's own fragments (under it and nothing else) are its
// pieces: the step block judged occluded whole (bar and base unselected, the
// base under the bar only) is picked from the bar's review. Without that
// relation the base is a hidden piece under another cluster: covered.
TEST(Fragments, AReviewedClustersOwnFragmentIsNoHiddenPiece) {
    const PlateScene s = stepScene(5);
    const CellIndices bar = s.cellsAt(20, 40, 26, 50, 12.0f);
    const CellIndices base = s.cellsAt(20, 40, 20, 25, 3.0f);
    UnselectedClusters u = unselectedClusters({bar, base}, {});
    u.unselected_fragments_of = {{1}, {}};
    const MatchResult m = matchClusters(s.map, {}, {stepTemplate(5)}, smallSceneParams(), u);
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_EQ(m.picks.size(), 1u) << m.review_outcomes[0];
    EXPECT_EQ(m.clusters[0].reviewed, 0);
    EXPECT_LT(translationError(m.picks[0], {10, 10, 0}), 0.2);
    u.unselected_fragments_of.clear();
    const MatchResult hidden = matchClusters(s.map, {}, {stepTemplate(5)}, smallSceneParams(), u);
    EXPECT_TRUE(hidden.picks.empty());
    EXPECT_NE(hidden.review_outcomes[0].find("lies under another cluster"), std::string::npos)
        << hidden.review_outcomes[0];
}

// The step block split at its middle (shadow col 15): neither bar nor base
// is half of the template, so neither is identified alone. Segmentation
// selected both (side by side, neither under the other): joined as one part.
TEST(Neighbours, ThePiecesOfOnePartSideBySideAreMatchedAsOne) {
    const PlateScene s = stepScene(15);
    const CellIndices base = s.cellsAt(20, 40, 20, 35, 3.0f);
    const CellIndices bar = s.cellsAt(20, 40, 36, 50, 12.0f);
    ASSERT_EQ(base.size(), 300u);
    ASSERT_EQ(bar.size(), 280u);
    const std::vector<Template> templates = {stepTemplate(15)};
    MatchingParams params = smallSceneParams();
    params.join_neighbours = false;
    const MatchResult apart = matchClusters(s.map, {base, bar}, templates, params);
    ASSERT_TRUE(apart.ok) << apart.message;
    EXPECT_FALSE(apart.clusters[0].assigned) << apart.clusters[0].reason;
    EXPECT_FALSE(apart.clusters[1].assigned) << apart.clusters[1].reason;
    EXPECT_TRUE(apart.picks.empty());

    const MatchResult m = matchClusters(s.map, {base, bar}, templates, smallSceneParams());
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_TRUE(m.clusters[0].joined_neighbours);
    EXPECT_EQ(m.clusters[0].joined_clusters, std::vector<int>{1});
    EXPECT_EQ(m.clusters[1].piece_of, 0);
    EXPECT_FALSE(m.clusters[1].assigned);
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_EQ(m.picks[0].cluster, 0);
    EXPECT_LT(translationError(m.picks[0], {10.0, 10.0, 0.0}), 0.05);
    EXPECT_GT(m.picks[0].overlap_percent, 95.0);

    // The base lies under something else (segmentation did not select it):
    // joined all the same, and the part is found whole.
    const MatchResult under = matchClusters(s.map, {bar}, templates, smallSceneParams(),
                                            unselectedClusters({base}, {{}}));
    ASSERT_TRUE(under.clusters[0].assigned) << under.clusters[0].reason;
    EXPECT_EQ(under.clusters[0].joined_unselected, std::vector<int>{0});
    EXPECT_LT(translationError(under.clusters[0].pick, {10.0, 10.0, 0.0}), 0.05);
}

// A narrow step block (12 rows: its long axis fixes the yaw) split at its
// shadow into base and bar side by side, and a slab (another part) 8 columns
// longer than the base: centred on the base alone it fits as tightly as the
// step's template, explains more of it (the step's bar is missing there)
// and reaches 4 columns over an unseen strip left of the base and 4 towards
// the bar, which covers it. A match covered by an unidentified neighbour may
// be a piece of a larger part: the two are tried as one, and the step
// explains both.
TEST(Neighbours, AMatchCoveredByAnUnidentifiedNeighbourIsTriedWithIt) {
    constexpr int kRows = 12;
    const Template step =
        profileTemplate("step", 1, kRows, 30, [](int c) { return stepHeight(c); });
    const Template slab = profileTemplate("slab", 2, kRows, 28, [](int) { return 3.0f; });
    PlateScene s;
    for (int r = 0; r < kRows; ++r) {
        for (int c = 0; c < 30; ++c) s.set(20 + r, 20 + c, stepHeight(c));
        for (int c = 14; c < 20; ++c) s.set(20 + r, c, kNaN);  // unseen left of the base
    }
    const CellIndices base = s.cellsAt(20, 20 + kRows, 20, 40, 3.0f);
    const CellIndices bar = s.cellsAt(20, 20 + kRows, 41, 50, 12.0f);
    const MatchResult alone = matchClusters(s.map, {base, bar}, {slab}, smallSceneParams());
    ASSERT_TRUE(alone.clusters[0].assigned) << alone.clusters[0].reason;
    EXPECT_TRUE(alone.clusters[0].covered) << alone.clusters[0].reason;
    EXPECT_FALSE(alone.clusters[1].assigned) << alone.clusters[1].reason;

    const MatchResult m = matchClusters(s.map, {base, bar}, {step, slab}, smallSceneParams());
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_EQ(m.clusters[0].pick.part, "step");
    EXPECT_TRUE(m.clusters[0].joined_neighbours);
    EXPECT_EQ(m.clusters[1].piece_of, 0) << m.clusters[1].reason;
    ASSERT_EQ(m.picks.size(), 1u) << m.clusters[0].reason;
    EXPECT_LT(translationError(m.picks[0], {10.0, 10.0, 0.0}), 0.05);
}

// Two halves of a square side by side, the left one flat, the right one
// studded (a checkerboard of cells 1 mm higher): the flat square template
// fits both (EF under max_error_mm) but explains only the left one: two
// parts, not one.
TEST(Neighbours, TwoPartsSideBySideAreNotJoined) {
    PlateScene s;
    for (int r = 10; r < 50; ++r) {
        for (int c = 10; c < 50; ++c) s.set(r, c, c >= 30 && (r + c) % 2 ? 6.0f : 5.0f);
    }
    const CellIndices left = s.cellsAt(10, 50, 10, 30, 5.0f);
    CellIndices right = s.cellsAt(10, 50, 30, 50, 5.0f);
    const CellIndices studs = s.cellsAt(10, 50, 30, 50, 6.0f);
    right.insert(right.end(), studs.begin(), studs.end());
    std::sort(right.begin(), right.end());
    const std::vector<Template> templates = {squareTemplate("square", 1, 40, 5.0f)};
    const MatchResult m = matchClusters(s.map, {left, right}, templates, smallSceneParams());
    ASSERT_TRUE(m.ok) << m.message;
    EXPECT_FALSE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_FALSE(m.clusters[1].assigned) << m.clusters[1].reason;
    EXPECT_EQ(m.clusters[1].piece_of, -1);
    EXPECT_TRUE(m.picks.empty());
    // The piece test keeps them apart: without it the union is one square.
    MatchingParams no_test = smallSceneParams();
    no_test.fragment_explained_percent = 0.0;
    const MatchResult joined = matchClusters(s.map, {left, right}, templates, no_test);
    EXPECT_TRUE(joined.clusters[0].joined_neighbours) << joined.clusters[0].reason;
}

// A square split into most of it, identified alone, and its last column,
// too small to be identified. The winner explains the column: a piece of the
// same part, no cluster of its own.
TEST(Neighbours, AnUnidentifiedPieceTheWinnerExplainsIsPartOfIt) {
    PlateScene s;
    for (int r = 10; r < 50; ++r) {
        for (int c = 10; c < 50; ++c) s.set(r, c, 5.0f);
    }
    const CellIndices most = s.cellsAt(10, 50, 10, 49, 5.0f);
    const CellIndices strip = s.cellsAt(10, 50, 49, 50, 5.0f);
    const MatchResult m = matchClusters(
        s.map, {most, strip}, {squareTemplate("square", 1, 40, 5.0f)}, smallSceneParams());
    ASSERT_TRUE(m.ok) << m.message;
    ASSERT_TRUE(m.clusters[0].assigned) << m.clusters[0].reason;
    EXPECT_FALSE(m.clusters[0].joined_neighbours);
    EXPECT_EQ(m.clusters[0].joined_clusters, std::vector<int>{1});
    EXPECT_EQ(m.clusters[1].piece_of, 0) << m.clusters[1].reason;
    EXPECT_EQ(m.picks.size(), 1u);
}

}  // namespace
}  // namespace pickcell
