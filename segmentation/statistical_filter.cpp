#include "segmentation/statistical_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "segmentation/grid_bounds.h"

namespace pickcell {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Squared distances from q to every cell of rows [r0, r1] x cols [c0, c1]
// appended to out; non-members (NaN) and distances beyond limit2 become +inf, so
// the loop has no branch and vectorises. Returns how many are finite.
std::size_t gather(const std::vector<Point3f>& pts, int cols, const Point3f& q, int r0, int r1,
                   int c0, int c1, float limit2, std::vector<float>* out) {
    std::size_t finite = 0;
    const int width = c1 - c0 + 1;
    for (int r = r0; r <= r1; ++r) {
        const Point3f* p = &pts[static_cast<std::size_t>(r) * cols + c0];
        const std::size_t at = out->size();
        out->resize(at + width);
        float* d = out->data() + at;
        for (int c = 0; c < width; ++c) {
            const float dx = p[c].x - q.x, dy = p[c].y - q.y, dz = p[c].z - q.z;
            const float d2 = dx * dx + dy * dy + dz * dz;  // NaN for non-members
            const bool in = d2 <= limit2;
            d[c] = in ? d2 : kInf;
            finite += in;
        }
    }
    return finite;
}

}  // namespace

NeighbourDistances meanNeighbourDistances(const RangeMap& map, const CellIndices& cells,
                                          int neighbours, double max_search_mm) {
    NeighbourDistances out;
    const int rows = map.rows(), cols = map.cols();
    const std::size_t k = static_cast<std::size_t>(neighbours);
    // Members only: other cells are NaN, so their distances fail every comparison.
    std::vector<Point3f> pts(map.size());
    std::vector<uint8_t> member(map.size(), 0);
    for (CellIndex i : cells) {
        pts[i] = map[i];
        member[i] = 1;
    }
    const GridBounds bounds = gridBounds(map, member);
    const float limit = static_cast<float>(max_search_mm), limit2 = limit * limit;
    out.d_mean.resize(cells.size());
    std::vector<float> buf;
    buf.reserve(256);
    // Smallest radius whose outside bound reaches t (the axis size if none does).
    auto radiusX = [&](int c, float x, float t) {
        int w = 1;
        while (w < cols && bounds.x.outside(c, x, w) < t) ++w;
        return w;
    };
    auto radiusY = [&](int r, float y, float t) {
        int w = 1;
        while (w < rows && bounds.y.outside(r, y, w) < t) ++w;
        return w;
    };
    // A window holding >= k candidates has a k-th distance t >= the true one, so
    // the window whose bounds reach t is provably enough: at most two passes.
    // With fewer than k candidates the binding axis doubles. Each cell starts
    // with the window its predecessor's k-th distance needed (neighbours agree).
    int wr = 1, wc = 1;
    for (std::size_t n = 0; n < cells.size(); ++n) {
        const CellIndex self = cells[n];
        const int r = map.rowOf(self), c = map.colOf(self);
        const Point3f q = pts[self];
        float result = kInf;
        for (;;) {
            buf.clear();
            const int r0 = std::max(0, r - wr), c0 = std::max(0, c - wc);
            const int c1 = std::min(cols - 1, c + wc);
            std::size_t finite =
                gather(pts, cols, q, r0, std::min(rows - 1, r + wr), c0, c1, limit2, &buf);
            buf[static_cast<std::size_t>(r - r0) * (c1 - c0 + 1) + (c - c0)] = kInf;  // self
            --finite;
            out.candidates += static_cast<long long>(buf.size());
            const float bx = bounds.x.outside(c, q.x, wc), by = bounds.y.outside(r, q.y, wr);
            if (finite >= k) {
                std::nth_element(buf.begin(), buf.begin() + (k - 1), buf.end());
                const float t = std::sqrt(buf[k - 1]);
                if (t <= std::min(bx, by)) {
                    double sum = 0.0;
                    for (std::size_t i = 0; i < k; ++i) sum += std::sqrt(buf[i]);
                    result = static_cast<float>(sum / k);
                    wc = radiusX(c, q.x, t);
                    wr = radiusY(r, q.y, t);
                    break;
                }
                wc = std::max(wc, radiusX(c, q.x, t));
                wr = std::max(wr, radiusY(r, q.y, t));
                continue;
            }
            // Every cell within `limit` is inside the window: fewer than k exist.
            if (std::min(bx, by) > limit) break;
            if (bx <= by) {
                wc = std::min(2 * wc, cols);
            } else {
                wr = std::min(2 * wr, rows);
            }
        }
        out.d_mean[n] = result;
        if (std::isinf(result)) ++out.isolated;
    }
    out.ok = true;
    out.message =
        std::to_string(cells.size()) + " points, " + std::to_string(out.isolated) + " isolated";
    return out;
}

DistanceStats distanceStats(const std::vector<float>& d_mean, const FilterParams& params) {
    DistanceStats s;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    std::size_t finite = 0;
    for (float d : d_mean) {
        if (!std::isfinite(d)) continue;
        lo = std::min(lo, static_cast<double>(d));
        hi = std::max(hi, static_cast<double>(d));
        ++finite;
    }
    if (finite == 0) {
        s.message = "no finite mean distance";
        return s;
    }
    const int bins = params.histogram_bins;
    s.min = lo;
    s.max = hi;
    s.bin_width = hi > lo ? (hi - lo) / bins : 0.0;
    s.histogram.assign(bins, 0);
    for (float d : d_mean) {
        if (!std::isfinite(d)) continue;
        const int b = s.bin_width > 0 ? static_cast<int>((d - lo) / s.bin_width) : 0;
        ++s.histogram[std::min(b, bins - 1)];
    }
    // μ: centre of the fullest bin (the first on ties), or the lowest d_mean.
    const int peak = static_cast<int>(std::max_element(s.histogram.begin(), s.histogram.end()) -
                                      s.histogram.begin());
    s.mu = params.mu == "min" ? lo : lo + (peak + 0.5) * s.bin_width;
    // q6827: linear interpolation of the cumulative histogram inside the crossing bin.
    const double target = 0.6827 * static_cast<double>(finite);
    double cumulative = 0.0;
    s.q6827 = hi;
    for (int b = 0; b < bins; ++b) {
        const double next = cumulative + s.histogram[b];
        if (next >= target && s.histogram[b] > 0) {
            s.q6827 = lo + (b + (target - cumulative) / s.histogram[b]) * s.bin_width;
            break;
        }
        cumulative = next;
    }
    s.sigma = std::max(0.0, s.q6827 - s.mu);
    s.threshold = s.mu + params.alpha * s.sigma;
    s.ok = true;
    s.message = "histogram of " + std::to_string(finite) + " mean distances";
    return s;
}

FilterResult statisticalFilter(const RangeMap& map, const CellIndices& cells,
                               const FilterParams& params) {
    FilterResult out;
    if (!params.enabled) {
        out.kept = cells;
        out.ok = true;
        out.message = "filter disabled";
        return out;
    }
    const NeighbourDistances nd =
        meanNeighbourDistances(map, cells, params.neighbours, params.max_search_mm);
    out.isolated = nd.isolated;
    out.stats = distanceStats(nd.d_mean, params);
    if (!out.stats.ok) {
        out.message = "statistical filter: " + out.stats.message;
        out.removed = static_cast<int>(cells.size());
        return out;
    }
    const float threshold = static_cast<float>(out.stats.threshold);
    out.kept.reserve(cells.size());
    for (std::size_t n = 0; n < cells.size(); ++n) {
        if (nd.d_mean[n] <= threshold) out.kept.push_back(cells[n]);
    }
    out.removed = static_cast<int>(cells.size() - out.kept.size());
    out.ok = true;
    out.message = "kept " + std::to_string(out.kept.size()) + " of " +
                  std::to_string(cells.size()) + " points";
    return out;
}

}  // namespace pickcell
