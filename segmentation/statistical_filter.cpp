#include "segmentation/statistical_filter.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "segmentation/grid_bounds.h"

namespace pickcell {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float sq(float v) { return v * v; }

// Squared distances from q to the member cells of rows [r0, r1] x cols [c0, c1]
// (the query included, at 0) that are <= t2, row-major, to the front of *packed;
// returns their number. *packed only grows, so no call pays for initialising more
// than it writes. Writes are unconditional and the count a sum of comparisons, so
// the loop has no data-dependent branch. The map is read in place (a copy in
// structure-of-arrays form cost more in memory traffic than it saved on a
// 2560 x 2000 map).
std::size_t packWindow(const RangeMap& map, const std::vector<uint8_t>& member, const Point3f& q,
                       int r0, int r1, int c0, int c1, float t2, std::vector<float>* packed) {
    const int cols = map.cols(), width = c1 - c0 + 1;
    const std::size_t n = static_cast<std::size_t>(r1 - r0 + 1) * width;
    if (packed->size() < n) packed->resize(n);
    float* out = packed->data();
    std::size_t m = 0;
    for (int r = r0; r <= r1; ++r) {
        const std::size_t at = static_cast<std::size_t>(r) * cols + c0;
        const Point3f* p = &map.cells()[at];
        const uint8_t* in = &member[at];
        for (int c = 0; c < width; ++c) {
            const float dx = p[c].x - q.x, dy = p[c].y - q.y, dz = p[c].z - q.z;
            const float d2 = in[c] ? dx * dx + dy * dy + dz * dz : kInf;
            out[m] = d2;
            m += d2 <= t2;
        }
    }
    return m;
}

// Sum of the square roots of the k smallest of d[0, m) (m >= k) and d[k - 1]: the
// k-th smallest after the selection, but with exactly k entries the last one, not
// necessarily the largest. It only seeds the next cell's window and pivot, which
// are proved again there, never a result; kept as is so the windows, the packed
// order and hence the sums stay bit-identical with the earlier gather.
void kNearestSum(float* d, std::size_t m, std::size_t k, double* sum, float* kth) {
    if (m > k) std::nth_element(d, d + (k - 1), d + m);
    double s = 0.0;
    for (std::size_t i = 0; i < k; ++i) s += std::sqrt(d[i]);
    *sum = s;
    *kth = d[k - 1];
}

}  // namespace

NeighbourDistances meanNeighbourDistances(const RangeMap& map, const CellIndices& cells,
                                          int neighbours, double max_search_mm, int threads) {
    NeighbourDistances out;
    const int rows = map.rows(), cols = map.cols();
    const std::size_t k = static_cast<std::size_t>(neighbours);
    thread_local std::vector<uint8_t> member_buffer;  // core/scratch.h
    cellMask(map, cells, &member_buffer);
    const std::vector<uint8_t>& member = member_buffer;
    const GridBounds bounds = gridBounds(map, member);
    const float limit = static_cast<float>(max_search_mm), limit2 = limit * limit;
    out.d_mean.resize(cells.size());
    // Smallest radius w >= 1 whose squared outside bound reaches t2 (the axis size
    // if none does). Squares throughout: sqrt(t2)^2 may round below t2, and the
    // proof below compares squared distances. The bound never decreases with w (the
    // lines outside a wider window are a subset), so the search may start at the
    // radius the previous cell needed and step down or up: same radius, fewer steps.
    auto radius = [](const AxisBound& axis, int i, float v, float t2, int hint) {
        const int n = axis.size();
        auto reaches = [&](int w) { return sq(axis.outside(i, v, w)) >= t2; };
        int w = std::min(std::max(hint, 1), n);
        if (w < n && !reaches(w)) {
            do ++w;
            while (w < n && !reaches(w));
        } else {
            while (w > 1 && reaches(w - 1)) --w;
        }
        return w;
    };
    auto radiusX = [&](int c, float x, float t2, int hint) {
        return radius(bounds.x, c, x, t2, hint);
    };
    auto radiusY = [&](int r, float y, float t2, int hint) {
        return radius(bounds.y, r, y, t2, hint);
    };
    // The query is its own nearest point (distance 0), so the k nearest others are
    // the k + 1 nearest of the window minus one zero: same sum, no special case.
    //
    // Proof of a window: if >= k + 1 of its points lie within `reach` = min(outside
    // bound, limit), they include the k + 1 nearest of the whole set (every point
    // outside is >= bound away). Only points <= reach2 are then candidates, and
    // fewer still: with a pivot p2 <= reach2, if >= k + 1 points are <= p2 the
    // k + 1 nearest are among them. The pivot is the previous cell's (k+1)-th
    // squared distance plus 30 %, so typically only a few more than k + 1 points
    // reach the selection.
    //
    // A window without k + 1 points within reach but with k + 1 within limit has a
    // (k+1)-th distance t >= the true one, so the window whose bounds reach t is
    // provably enough. With fewer points the binding axis doubles. Each cell starts
    // with the window its predecessor's t needed (neighbours agree).
    const std::size_t k1 = k + 1;
    // The cells in fixed chunks, each starting from the smallest window, so
    // the result does not depend on how many threads share the chunks.
    constexpr std::size_t kChunk = 4096;
    const std::size_t chunks = (cells.size() + kChunk - 1) / kChunk;
    std::vector<long long> chunk_candidates(chunks, 0);
    auto runChunk = [&](std::size_t chunk) {
        std::vector<float> near(256);  // reused: no allocation per cell
        int wr = 1, wc = 1;
        float pivot2 = kInf;
        long long candidates = 0;
        const std::size_t end = std::min(cells.size(), (chunk + 1) * kChunk);
        for (std::size_t n = chunk * kChunk; n < end; ++n) {
            const CellIndex self = cells[n];
            const int r = map.rowOf(self), c = map.colOf(self);
            const Point3f q = map[self];
            float result = kInf;
            for (;;) {
                const float bx = bounds.x.outside(c, q.x, wc), by = bounds.y.outside(r, q.y, wr);
                const float bound = std::min(bx, by), reach2 = std::min(sq(bound), limit2);
                const int r0 = std::max(0, r - wr), r1 = std::min(rows - 1, r + wr);
                const int c0 = std::max(0, c - wc), c1 = std::min(cols - 1, c + wc);
                const float p2 = std::min(pivot2, reach2);
                candidates += static_cast<long long>(r1 - r0 + 1) * (c1 - c0 + 1);
                const std::size_t m = packWindow(map, member, q, r0, r1, c0, c1, p2, &near);
                if (m >= k1) {
                    double sum = 0.0;
                    float t2 = 0.0f;
                    kNearestSum(near.data(), m, k1, &sum, &t2);
                    result = static_cast<float>(sum / k);
                    wc = radiusX(c, q.x, t2, wc);
                    wr = radiusY(r, q.y, t2, wr);
                    pivot2 = 1.15f * t2;
                    break;
                }
                pivot2 = kInf;
                if (p2 < reach2 &&
                    packWindow(map, member, q, r0, r1, c0, c1, reach2, &near) >= k1) {
                    continue;  // the pivot was too tight: this window suffices
                }
                const std::size_t m_all = packWindow(map, member, q, r0, r1, c0, c1, limit2, &near);
                if (m_all >= k1) {
                    std::nth_element(near.begin(), near.begin() + (k1 - 1), near.begin() + m_all);
                    wc = std::max(wc, radiusX(c, q.x, near[k1 - 1], wc));
                    wr = std::max(wr, radiusY(r, q.y, near[k1 - 1], wr));
                    continue;
                }
                // Every cell within `limit` is inside the window: fewer than k exist.
                if (bound > limit) break;
                if (bx <= by) {
                    wc = std::min(2 * wc, cols);
                } else {
                    wr = std::min(2 * wr, rows);
                }
            }
            out.d_mean[n] = result;
        }
        chunk_candidates[chunk] = candidates;
    };
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute(
        [&] { tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t i) { runChunk(i); }); });
    for (long long n : chunk_candidates) out.candidates += n;
    for (float d : out.d_mean) out.isolated += std::isinf(d) ? 1 : 0;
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
        meanNeighbourDistances(map, cells, params.neighbours, params.max_search_mm, params.threads);
    out.isolated = nd.isolated;
    if (!cells.empty() && nd.isolated == static_cast<int>(cells.size())) {
        // Only stray cells (an empty plate's noise): no distance statistics
        // exist, and every cell would fail any threshold anyway.
        out.removed = nd.isolated;
        out.ok = true;
        out.message = "all " + std::to_string(cells.size()) + " points are isolated: none kept";
        return out;
    }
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
