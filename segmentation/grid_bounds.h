#pragma once
// Lower bounds on the distance from a cell to every cell outside a window
// around it, so that searches on the organised grid can stop provably.
//
// Real cells carry their own x and y (method.md §1), so the nominal spacing
// proves nothing. Instead, for a set S of cells, let X_c = [min x, max x] over
// the cells of S in column c. Every cell of S in a column c' > c + R has
// x' in U = [min_{c'>c+R} min X_c', max_{c'>c+R} max X_c'] (a suffix range),
// so |x' - x| >= dist(x, U); the same holds to the left with a prefix range,
// and along y per row. A cell outside the window (|c'-c| > Rc or |r'-r| > Rr)
// is then at least min(bx(c, Rc), by(r, Rr)) away, whatever the z.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/range_map.h"

namespace pickcell {

// One axis (x over columns or y over rows) of the bound.
class AxisBound {
  public:
    AxisBound() = default;
    // lo[i] / hi[i]: coordinate range of the set's cells in line i (lo > hi if none).
    AxisBound(std::vector<float> lo, std::vector<float> hi);

    int size() const { return static_cast<int>(lo_.size()); }
    // Smallest |v' - v| over the set's cells in lines i' with |i' - i| > radius;
    // +inf if there are none.
    // Branch-free (the k-NN search calls it several times per cell): an index
    // past either end selects the sentinel, an empty range.
    float outside(int i, float v, int radius) const {
        const int hi = std::min(i + radius + 1, size()), lo = std::max(i - radius, 0);
        return std::min(toInterval(v, suf_lo_[hi], suf_hi_[hi]),
                        toInterval(v, pre_lo_[lo], pre_hi_[lo]));
    }
    // Same, for every v in the line's own range [lo_i, hi_i] (a per-line bound).
    float outsideLine(int i, int radius) const;
    // Smallest radius with outsideLine(i, radius) >= d (at most size()).
    int radiusFor(int i, float d) const;

  private:
    // Distance from finite v to [lo, hi]; +inf for the empty range [+inf, -inf]
    // (the only empty one here: every range starts as it and only grows).
    static float toInterval(float v, float lo, float hi) {
        return std::max(0.0f, std::max(lo - v, v - hi));
    }
    std::vector<float> lo_, hi_;          // per line
    std::vector<float> pre_lo_, pre_hi_;  // [j]: range of lines [0, j), size n + 1
    std::vector<float> suf_lo_, suf_hi_;  // [j]: range of lines [j, n), size n + 1
};

struct GridBounds {
    AxisBound x;  // over columns
    AxisBound y;  // over rows
};

// Bounds of the set of `cells` (any order).
GridBounds gridBounds(const RangeMap& map, const CellIndices& cells);

}  // namespace pickcell
