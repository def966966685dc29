#include "segmentation/grid_bounds.h"

#include <algorithm>
#include <cmath>

namespace pickcell {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Distance between [a_lo, a_hi] and [b_lo, b_hi]; +inf if either is empty.
float betweenIntervals(float a_lo, float a_hi, float b_lo, float b_hi) {
    if (a_lo > a_hi || b_lo > b_hi) return kInf;
    return std::max({0.0f, b_lo - a_hi, a_lo - b_hi});
}

}  // namespace

AxisBound::AxisBound(std::vector<float> lo, std::vector<float> hi)
    : lo_(std::move(lo)), hi_(std::move(hi)) {
    const int n = size();
    pre_lo_.assign(n + 1, kInf);
    pre_hi_.assign(n + 1, -kInf);
    suf_lo_.assign(n + 1, kInf);
    suf_hi_.assign(n + 1, -kInf);
    for (int i = 0; i < n; ++i) {
        pre_lo_[i + 1] = std::min(lo_[i], pre_lo_[i]);
        pre_hi_[i + 1] = std::max(hi_[i], pre_hi_[i]);
    }
    for (int i = n - 1; i >= 0; --i) {
        suf_lo_[i] = std::min(lo_[i], suf_lo_[i + 1]);
        suf_hi_[i] = std::max(hi_[i], suf_hi_[i + 1]);
    }
}

float AxisBound::outsideLine(int i, int radius) const {
    const int hi = std::min(i + radius + 1, size()), lo = std::max(i - radius, 0);
    return std::min(betweenIntervals(lo_[i], hi_[i], suf_lo_[hi], suf_hi_[hi]),
                    betweenIntervals(lo_[i], hi_[i], pre_lo_[lo], pre_hi_[lo]));
}

int AxisBound::radiusFor(int i, float d) const {
    int radius = 0;
    while (radius < size() && outsideLine(i, radius) < d) ++radius;
    return radius;
}

GridBounds gridBounds(const RangeMap& map, const CellIndices& cells) {
    std::vector<float> col_lo(map.cols(), kInf), col_hi(map.cols(), -kInf);
    std::vector<float> row_lo(map.rows(), kInf), row_hi(map.rows(), -kInf);
    forEachRowCol(cells, 0, static_cast<CellIndex>(cells.size()), map.cols(),
                  [&](CellIndex i, int r, int c) {
                      const Point3f& p = map[i];
                      col_lo[c] = std::min(col_lo[c], p.x);
                      col_hi[c] = std::max(col_hi[c], p.x);
                      row_lo[r] = std::min(row_lo[r], p.y);
                      row_hi[r] = std::max(row_hi[r], p.y);
                  });
    return {AxisBound(std::move(col_lo), std::move(col_hi)),
            AxisBound(std::move(row_lo), std::move(row_hi))};
}

}  // namespace pickcell
