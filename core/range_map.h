#pragma once
// The organised range map: the one currency between pickcell's stages.
//
// Rows are profiles (scan direction y), columns are positions along the laser
// line (x). Every cell holds an XYZ point in millimetres in the global
// reference frame GR (method.md §1); a cell the sensor did not see is NaN in
// all three coordinates. A subset of the map (a cluster, the plate) is a set of
// cell indices or a mask, never a copy of the points.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace pickcell {

struct Point3f {
    float x = std::numeric_limits<float>::quiet_NaN();
    float y = std::numeric_limits<float>::quiet_NaN();
    float z = std::numeric_limits<float>::quiet_NaN();

    bool valid() const { return !std::isnan(z); }
};

// Nominal grid of the map: where column c and row r would lie on a perfect
// stage. Real cells carry their own x and y (acceleration ramps, per-column
// calibration), so the grid is for windows and images, not for geometry.
// spacing == 0 means "unknown" (e.g. an imported cloud of unknown geometry).
struct GridSpec {
    double x_origin_mm = 0.0;   // x of column 0
    double x_spacing_mm = 0.0;  // x step per column
    double y_origin_mm = 0.0;   // y of row 0
    double y_spacing_mm = 0.0;  // y step per row
};

// Per-profile metadata as the acquisition recorded it.
struct RowInfo {
    double y_mm = 0.0;         // stage position of the profile
    double timestamp_s = 0.0;  // camera time of the profile
    int64_t encoder = 0;       // encoder count of the profile
};

// Index of a cell: row * cols + col.
using CellIndex = int32_t;
using CellIndices = std::vector<CellIndex>;

struct CellBox {  // inclusive bounds in (row, col); empty when row_min > row_max
    int row_min = 0, row_max = -1, col_min = 0, col_max = -1;
    bool empty() const { return row_min > row_max || col_min > col_max; }
    // Widened by m cells on every side (not clipped to any map).
    CellBox grown(int m) const { return {row_min - m, row_max + m, col_min - m, col_max + m}; }
};

class RangeMap {
  public:
    RangeMap() = default;
    RangeMap(int rows, int cols);  // every cell missing (NaN), rows metadata zeroed

    int rows() const { return rows_; }
    int cols() const { return cols_; }
    std::size_t size() const { return cells_.size(); }
    bool empty() const { return cells_.empty(); }

    CellIndex index(int row, int col) const { return row * cols_ + col; }
    int rowOf(CellIndex i) const { return i / cols_; }
    int colOf(CellIndex i) const { return i % cols_; }

    const Point3f& at(int row, int col) const { return cells_[index(row, col)]; }
    Point3f& at(int row, int col) { return cells_[index(row, col)]; }
    const Point3f& operator[](CellIndex i) const { return cells_[i]; }
    Point3f& operator[](CellIndex i) { return cells_[i]; }

    const std::vector<Point3f>& cells() const { return cells_; }
    std::vector<Point3f>& cells() { return cells_; }

    GridSpec grid;
    std::vector<RowInfo> row_info;  // one entry per row

  private:
    int rows_ = 0;
    int cols_ = 0;
    std::vector<Point3f> cells_;
};

// Indices of every valid (non-NaN) cell, in row-major order.
CellIndices validCells(const RangeMap& map);
std::size_t countValid(const RangeMap& map);

// Calls visit(i, row, col) for cells[begin, end) in list order. One division
// per run of cells in one row instead of one per cell: cell lists are mostly
// row-major, so the row changes rarely (any order stays correct, only slower).
template <class Visit>
void forEachRowCol(const CellIndices& cells, CellIndex begin, CellIndex end, int cols,
                   Visit&& visit) {
    int r = -1;
    CellIndex row_start = 0, row_end = 0;  // [row_start, row_end) = the cells of row r
    for (CellIndex k = begin; k < end; ++k) {
        const CellIndex i = cells[k];
        if (i < row_start || i >= row_end) {
            r = i / cols;
            row_start = r * cols;
            row_end = row_start + cols;
        }
        visit(i, r, i - row_start);
    }
}

// Calls visit(v) for the grid 8-neighbours v of u inside the map, row by row.
// Almost every cell is off the border: eight fixed offsets, no bound tests.
template <class Visit>
void forEachNeighbour8(CellIndex u, int rows, int cols, Visit&& visit) {
    const int r = u / cols, c = u - r * cols;
    if (r > 0 && r + 1 < rows && c > 0 && c + 1 < cols) {
        const CellIndex up = u - cols, down = u + cols;
        visit(up - 1), visit(up), visit(up + 1);
        visit(u - 1), visit(u + 1);
        visit(down - 1), visit(down), visit(down + 1);
        return;
    }
    for (int r2 = std::max(0, r - 1); r2 <= std::min(rows - 1, r + 1); ++r2) {
        for (int c2 = std::max(0, c - 1); c2 <= std::min(cols - 1, c + 1); ++c2) {
            if (r2 != r || c2 != c) visit(r2 * cols + c2);
        }
    }
}

// Bounding box in (row, col) of a set of cells.
CellBox boundingBox(const RangeMap& map, const CellIndices& cells);
// Mean z of the cells (all valid), 0 for none.
double meanZ(const RangeMap& map, const CellIndices& cells);
// The sorted union of cell sets.
CellIndices cellUnion(const std::vector<const CellIndices*>& sets);
// Both boxes non-empty and intersecting on both axes; the intersection in
// *overlap (if given).
bool boxesOverlap(const CellBox& a, const CellBox& b, CellBox* overlap = nullptr);

// A copy of the map restricted to the given cells (others set missing); same
// size and grid, so indices stay valid.
RangeMap masked(const RangeMap& map, const CellIndices& cells);

// Bitwise equality of two maps, NaN == NaN (used by round-trip checks).
bool identical(const RangeMap& a, const RangeMap& b);

}  // namespace pickcell
