// touchingPieces (matching/piece_contacts.h) on a hand-built grid: which
// clusters a cluster touches, directly or across a strip no cluster holds.
#include "matching/piece_contacts.h"

#include <gtest/gtest.h>

namespace pickcell {
namespace {

// A 10 x 40 map of valid cells at z 1; Block(c0, c1) is rows 2-7, cols [c0, c1).
struct Strip {
    RangeMap map{10, 40};
    Strip() {
        for (int r = 0; r < 10; ++r) {
            for (int c = 0; c < 40; ++c) map.at(r, c) = {float(c), float(r), 1.0f};
        }
    }
    CellIndices block(int c0, int c1) const {
        CellIndices out;
        for (int r = 2; r < 8; ++r) {
            for (int c = c0; c < c1; ++c) out.push_back(map.index(r, c));
        }
        return out;
    }
    void dark(int c0, int c1) {  // no data in cols [c0, c1)
        for (int r = 0; r < 10; ++r) {
            for (int c = c0; c < c1; ++c) map.at(r, c) = Point3f{};
        }
    }
};

TEST(PieceContacts, AdjacentClustersTouch) {
    const Strip s;
    const auto t =
        touchingPieces(s.map, {s.block(0, 10), s.block(10, 20)}, {s.block(20, 30)}, {1, 1}, 0);
    EXPECT_EQ(t[0], std::vector<int>({1}));
    EXPECT_EQ(t[1], std::vector<int>({0, 2}));  // the other anchor, then the other cluster
}

TEST(PieceContacts, AGapOfUpToGapCellsStillTouches) {
    Strip s;
    s.dark(10, 13);  // a shadow 3 cells wide
    const std::vector<CellIndices> anchors = {s.block(0, 10)};
    EXPECT_EQ(touchingPieces(s.map, anchors, {s.block(13, 20)}, {1}, 3)[0], std::vector<int>({1}));
    EXPECT_TRUE(touchingPieces(s.map, anchors, {s.block(13, 20)}, {1}, 2)[0].empty());
    // Data no cluster holds (cols 13-14: a wall the filter removed) bridges
    // like no data; a cluster behind the first one met is not reached.
    const std::vector<CellIndices> others = {s.block(15, 20), s.block(20, 30)};
    EXPECT_EQ(touchingPieces(s.map, anchors, others, {1}, 5)[0], std::vector<int>({1}));
    EXPECT_TRUE(touchingPieces(s.map, anchors, others, {1}, 4)[0].empty());
}

TEST(PieceContacts, OnlyWantedAnchorsAreSearched) {
    const Strip s;
    const auto t = touchingPieces(s.map, {s.block(0, 10), s.block(10, 20)}, {}, {0, 1}, 0);
    EXPECT_TRUE(t[0].empty());
    EXPECT_EQ(t[1], std::vector<int>({0}));
    EXPECT_TRUE(touchingPieces(s.map, {s.block(0, 10)}, {s.block(10, 20)}, {0}, 5)[0].empty());
}

// Anchors 0-2, one other cluster (id 3). 0 touches 1 and 3; 1 touches 0 and
// 2; 2 touches 1 but is identified.
TEST(PieceContacts, UnionsPairEachUnidentifiedPieceOnceAndAllAtOnce) {
    const std::vector<std::vector<int>> touching = {{1, 3}, {0, 2}, {1}};
    const std::vector<uint8_t> unidentified = {1, 1, 0, 1};
    const std::vector<PieceUnion> u = pieceUnions(touching, unidentified);
    ASSERT_EQ(u.size(), 3u);
    EXPECT_EQ(u[0].anchor, 0);
    EXPECT_EQ(u[0].pieces, std::vector<int>({1}));
    EXPECT_EQ(u[1].pieces, std::vector<int>({3}));
    EXPECT_EQ(u[2].pieces, std::vector<int>({1, 3}));  // all of 0's pieces at once
    // Anchor 1: the pair with 0 is 0's; 2 is identified: nothing of its own.
    for (const PieceUnion& p : u) EXPECT_EQ(p.anchor, 0);
}

}  // namespace
}  // namespace pickcell
