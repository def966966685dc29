#include "core/range_map.h"

#include <algorithm>
#include <cstring>

namespace pickcell {

RangeMap::RangeMap(int rows, int cols)
    : row_info(static_cast<std::size_t>(rows)),
      rows_(rows),
      cols_(cols),
      cells_(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {}

CellIndices validCells(const RangeMap& map) {
    CellIndices out;
    out.reserve(map.size());
    for (CellIndex i = 0; i < static_cast<CellIndex>(map.size()); ++i) {
        if (map[i].valid()) out.push_back(i);
    }
    return out;
}

std::size_t countValid(const RangeMap& map) {
    return static_cast<std::size_t>(std::count_if(map.cells().begin(), map.cells().end(),
                                                  [](const Point3f& p) { return p.valid(); }));
}

CellBox boundingBox(const RangeMap& map, const CellIndices& cells) {
    CellBox box;
    if (cells.empty()) return box;
    box.row_min = box.col_min = std::numeric_limits<int>::max();
    box.row_max = box.col_max = std::numeric_limits<int>::min();
    forEachRowCol(cells, 0, static_cast<CellIndex>(cells.size()), map.cols(),
                  [&](CellIndex, int r, int c) {
                      box.row_min = std::min(box.row_min, r);
                      box.row_max = std::max(box.row_max, r);
                      box.col_min = std::min(box.col_min, c);
                      box.col_max = std::max(box.col_max, c);
                  });
    return box;
}

double meanZ(const RangeMap& map, const CellIndices& cells) {
    double sum = 0.0;
    for (CellIndex i : cells) sum += map[i].z;
    return cells.empty() ? 0.0 : sum / static_cast<double>(cells.size());
}

CellIndices cellUnion(const std::vector<const CellIndices*>& sets) {
    CellIndices cells;
    for (const CellIndices* s : sets) cells.insert(cells.end(), s->begin(), s->end());
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

bool boxesOverlap(const CellBox& a, const CellBox& b, CellBox* overlap) {
    if (a.empty() || b.empty()) return false;
    CellBox o{std::max(a.row_min, b.row_min), std::min(a.row_max, b.row_max),
              std::max(a.col_min, b.col_min), std::min(a.col_max, b.col_max)};
    if (o.empty()) return false;
    if (overlap) *overlap = o;
    return true;
}

RangeMap masked(const RangeMap& map, const CellIndices& cells) {
    RangeMap out(map.rows(), map.cols());
    out.grid = map.grid;
    out.row_info = map.row_info;
    for (CellIndex i : cells) out[i] = map[i];
    return out;
}

bool identical(const RangeMap& a, const RangeMap& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
    // memcmp compares NaN payloads bit for bit, which is what "lossless" means.
    if (std::memcmp(a.cells().data(), b.cells().data(), a.size() * sizeof(Point3f)) != 0) {
        return false;
    }
    for (std::size_t r = 0; r < a.row_info.size(); ++r) {
        const RowInfo &p = a.row_info[r], &q = b.row_info[r];
        if (p.y_mm != q.y_mm || p.timestamp_s != q.timestamp_s || p.encoder != q.encoder) {
            return false;
        }
    }
    return a.row_info.size() == b.row_info.size();
}

}  // namespace pickcell
