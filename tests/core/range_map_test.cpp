#include "core/range_map.h"

#include <gtest/gtest.h>

namespace pickcell {
namespace {

TEST(RangeMap, NewMapIsAllMissing) {
    const RangeMap map(3, 4);
    EXPECT_EQ(map.rows(), 3);
    EXPECT_EQ(map.cols(), 4);
    EXPECT_EQ(map.size(), 12u);
    EXPECT_EQ(map.row_info.size(), 3u);
    EXPECT_EQ(countValid(map), 0u);
    EXPECT_TRUE(std::isnan(map.at(2, 3).x));
}

TEST(RangeMap, IndexIsRowMajor) {
    const RangeMap map(5, 7);
    EXPECT_EQ(map.index(2, 3), 17);
    EXPECT_EQ(map.rowOf(17), 2);
    EXPECT_EQ(map.colOf(17), 3);
}

TEST(RangeMap, ValidCellsAndBoundingBox) {
    RangeMap map(6, 8);
    map.at(1, 2) = {1.f, 2.f, 3.f};
    map.at(4, 6) = {4.f, 5.f, 6.f};
    map.at(3, 1) = {0.f, 0.f, 1.f};
    const CellIndices valid = validCells(map);
    ASSERT_EQ(valid, (CellIndices{map.index(1, 2), map.index(3, 1), map.index(4, 6)}));
    const CellBox box = boundingBox(map, valid);
    EXPECT_EQ(box.row_min, 1);
    EXPECT_EQ(box.row_max, 4);
    EXPECT_EQ(box.col_min, 1);
    EXPECT_EQ(box.col_max, 6);
    EXPECT_TRUE(boundingBox(map, {}).empty());
}

TEST(RangeMap, MaskedKeepsOnlyTheGivenCells) {
    RangeMap map(2, 2);
    for (CellIndex i = 0; i < 4; ++i) map[i] = {float(i), 0.f, 1.f};
    map.grid.x_spacing_mm = 0.5;
    const RangeMap m = masked(map, {1, 2});
    EXPECT_EQ(countValid(m), 2u);
    EXPECT_FLOAT_EQ(m[1].x, 1.f);
    EXPECT_FALSE(m[0].valid());
    EXPECT_DOUBLE_EQ(m.grid.x_spacing_mm, 0.5);
}

TEST(RangeMap, IdenticalComparesCellsAndRows) {
    RangeMap a(2, 3), b(2, 3);
    EXPECT_TRUE(identical(a, b));  // NaN cells compare equal bit for bit
    a.at(0, 1) = {1.f, 2.f, 3.f};
    EXPECT_FALSE(identical(a, b));
    b.at(0, 1) = {1.f, 2.f, 3.f};
    EXPECT_TRUE(identical(a, b));
    b.row_info[1].encoder = 7;
    EXPECT_FALSE(identical(a, b));
    EXPECT_FALSE(identical(a, RangeMap(3, 2)));
}

}  // namespace
}  // namespace pickcell
