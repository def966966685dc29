#include "segmentation/statistical_filter.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "segmentation/grid_bounds.h"
#include "segmentation/lanes.h"

namespace pickcell {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float sq(float v) { return v * v; }

#define PICKCELL_SEARCH_INLINE [[gnu::always_inline]] inline

// The set's cells as three coordinate planes (structure of arrays) over the
// map, z NaN for every other cell: a window row is then contiguous floats per
// axis, and a cell outside the set gets a NaN distance, which no comparison
// accepts (its x and y are left as they are). Padded by one vector of the
// widest lanes, so a row's last lanes may read past the map's end.
struct Planes {
    std::vector<float> x, y, z;
};

void fillPlanes(const RangeMap& map, const CellIndices& cells, Planes* planes) {
    const std::size_t n = map.size() + lanes::kMaxWidth;
    planes->x.resize(n);
    planes->y.resize(n);
    planes->z.assign(n, std::numeric_limits<float>::quiet_NaN());
    for (CellIndex i : cells) {
        const Point3f& p = map[i];
        planes->x[i] = p.x;
        planes->y[i] = p.y;
        planes->z[i] = p.z;
    }
}

// Squared distances from q to the cells of rows [r0, r1] x cols [c0, c1], the
// query included (at 0), row-major and dense in *out, NaN-padded to whole lane
// vectors; returns their number. Each row is computed in whole vectors and
// stored at its dense offset: the lanes past the row's end are overwritten by
// the next row (or the padding), so no lane needs a mask.
template <int kW>
PICKCELL_SEARCH_INLINE std::size_t windowDistances(const Planes& planes, int cols, const Point3f& q,
                                                   int r0, int r1, int c0, int c1,
                                                   std::vector<float>* out) {
    using Lanes = lanes::Lanes<kW>;
    const int width = c1 - c0 + 1, blocks = (width + kW - 1) / kW;
    const std::size_t cells = static_cast<std::size_t>(r1 - r0 + 1) * width;
    const std::size_t n = (cells + kW - 1) / kW;
    if (out->size() < cells + 2 * kW) out->resize(cells + 2 * kW);
    const Lanes qx = lanes::splat<kW>(q.x), qy = lanes::splat<kW>(q.y), qz = lanes::splat<kW>(q.z);
    // The planes' data pointers in registers: the stores (memcpy) may alias
    // anything, so reading them through the vectors reloaded them every block.
    const float *px = planes.x.data(), *py = planes.y.data(), *pz = planes.z.data();
    float* d = out->data();
    for (int r = r0; r <= r1; ++r, d += width) {
        const std::size_t row = static_cast<std::size_t>(r) * cols + c0;
        for (int b = 0; b < blocks; ++b) {
            const std::size_t at = row + static_cast<std::size_t>(b) * kW;
            const Lanes dx = lanes::load<kW>(px + at) - qx, dy = lanes::load<kW>(py + at) - qy,
                        dz = lanes::load<kW>(pz + at) - qz;
            lanes::store<kW>(d + b * kW, dx * dx + dy * dy + dz * dz);
        }
    }
    std::fill(out->begin() + cells, out->begin() + n * kW, std::numeric_limits<float>::quiet_NaN());
    return n;
}

// The k nearest-neighbour search of one chunk of cells, keeping between cells
// the window radii and the (k+1)-th squared distance of the last one.
//
// The query is its own nearest point (distance 0), so the k nearest others are
// the k + 1 nearest of the window minus one zero: same sum, no special case.
//
// Proof of a window: if >= k + 1 of its points lie within `reach` = min(outside
// bound, limit), they include the k + 1 nearest of the whole set (every point
// outside is >= bound away), and they are the k + 1 smallest of the window.
//
// A window without k + 1 points within reach but with k + 1 within limit has a
// (k+1)-th distance t >= the true one, so the window whose bounds reach t is
// provably enough. With fewer points the binding axis doubles. Each cell starts
// with the window its predecessor's t needed (neighbours agree).
// W: lanes per vector; the result is the same for 4 and 8 (lanes.h).
template <int W>
class WindowSearch {
  public:
    WindowSearch(const RangeMap& map, const Planes& planes, const GridBounds& bounds, std::size_t k,
                 float limit)
        : map_(map), planes_(planes), bounds_(bounds), k1_(k + 1), limit_(limit) {}

    // d_mean of the cell, +inf if fewer than k other cells lie within the limit.
    PICKCELL_SEARCH_INLINE float meanDistance(CellIndex self) {
        const int rows = map_.rows(), cols = map_.cols();
        const int r = map_.rowOf(self), c = map_.colOf(self);
        const Point3f q = map_[self];
        const float limit2 = limit_ * limit_;
        for (;;) {
            const float bx = bounds_.x.outside(c, q.x, wc_), by = bounds_.y.outside(r, q.y, wr_);
            const float bound = std::min(bx, by), reach2 = std::min(sq(bound), limit2);
            const int r0 = std::max(0, r - wr_), r1 = std::min(rows - 1, r + wr_);
            const int c0 = std::max(0, c - wc_), c1 = std::min(cols - 1, c + wc_);
            candidates += static_cast<long long>(r1 - r0 + 1) * (c1 - c0 + 1);
            const std::size_t n = windowDistances<W>(planes_, cols, q, r0, r1, c0, c1, &d_);
            const float* d = d_.data();
            if (scratch_.size() < n * W) scratch_.resize(n * W);
            const lanes::Survey around = lanes::survey<W>(d, n, reach2, std::min(split2_, reach2));
            if (around.within_reach >= k1_) {
                const lanes::Kth t =
                    lanes::kthSmallest<W>(d, n, k1_, around, kSteps, scratch_.data());
                // The k + 1 smallest: those below t and t as often as needed.
                const double sum = lanes::rootSumBelow<W>(d, n, t.value) +
                                   static_cast<double>(k1_ - t.below) * std::sqrt(t.value);
                sizeWindow(r, c, q, t.value);
                split2_ = t.value;
                return static_cast<float>(sum / static_cast<double>(k1_ - 1));
            }
            const lanes::Survey beyond = lanes::survey<W>(d, n, limit2, reach2);
            if (beyond.within_reach >= k1_) {
                const lanes::Kth t =
                    lanes::kthSmallest<W>(d, n, k1_, beyond, kSteps, scratch_.data());
                wc_ = std::max(wc_, radius(bounds_.x, c, q.x, t.value, wc_));
                wr_ = std::max(wr_, radius(bounds_.y, r, q.y, t.value, wr_));
                continue;
            }
            // Every cell within `limit` is inside the window (or every cell of
            // the set is: an unbounded limit): fewer than k exist.
            if (bound > limit_ || std::isinf(bound)) return kInf;
            if (bx <= by) {
                wc_ = std::min(2 * wc_, cols);
            } else {
                wr_ = std::min(2 * wr_, rows);
            }
        }
    }

    long long candidates = 0;  // window cells visited

  private:
    static constexpr int kSteps = 6;  // values walked before a full selection
    // The next cell's window: the radii that prove t2 here. They only decide the
    // cost, never the result, so they are kept while t2 stays within
    // [0.8, 1] of the value they were sized for on this row (the next cell,
    // one column on, most likely needs the same).
    void sizeWindow(int r, int c, const Point3f& q, float t2) {
        if (r == sized_row_ && t2 <= sized2_ && t2 >= 0.8f * sized2_) return;
        wc_ = radius(bounds_.x, c, q.x, t2, wc_);
        wr_ = radius(bounds_.y, r, q.y, t2, wr_);
        sized_row_ = r;
        sized2_ = t2;
    }
    // Smallest radius w >= 1 whose squared outside bound reaches t2 (the axis size
    // if none does). Squares throughout: sqrt(t2)^2 may round below t2, and the
    // proof compares squared distances. The bound never decreases with w (the
    // lines outside a wider window are a subset), so the search may start at the
    // radius the previous cell needed and step down or up: same radius, fewer steps.
    static int radius(const AxisBound& axis, int i, float v, float t2, int hint) {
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
    }

    const RangeMap& map_;
    const Planes& planes_;
    const GridBounds& bounds_;
    const std::size_t k1_;
    const float limit_;
    int wr_ = 1, wc_ = 1;
    int sized_row_ = -1;  // row and t2 the radii were computed for
    float sized2_ = 0.0f;
    float split2_ = 0.0f;
    std::vector<float> d_;
    std::vector<float> scratch_;
};

// One chunk of cells with W lanes: d_mean[n] for n in [begin, end), returns
// the window cells visited. The search is inlined here, so each width's
// instance is compiled with the instructions of its function's target.
template <int W>
PICKCELL_SEARCH_INLINE long long searchChunk(const RangeMap& map, const Planes& planes,
                                             const GridBounds& bounds, const CellIndices& cells,
                                             std::size_t begin, std::size_t end, int neighbours,
                                             float limit, float* d_mean) {
    WindowSearch<W> search(map, planes, bounds, static_cast<std::size_t>(neighbours), limit);
    for (std::size_t n = begin; n < end; ++n) d_mean[n] = search.meanDistance(cells[n]);
    return search.candidates;
}

long long searchChunk4(const RangeMap& map, const Planes& planes, const GridBounds& bounds,
                       const CellIndices& cells, std::size_t begin, std::size_t end, int neighbours,
                       float limit, float* d_mean) {
    return searchChunk<4>(map, planes, bounds, cells, begin, end, neighbours, limit, d_mean);
}

using SearchChunk = long long (*)(const RangeMap&, const Planes&, const GridBounds&,
                                  const CellIndices&, std::size_t, std::size_t, int, float, float*);

#if defined(__x86_64__) && defined(__GNUC__)
// AVX2: five 8-lane vectors per window instead of nine 4-lane ones (the
// default x86-64 target has SSE only). Called only where the CPU has AVX2.
__attribute__((target("avx2"))) long long searchChunk8(const RangeMap& map, const Planes& planes,
                                                       const GridBounds& bounds,
                                                       const CellIndices& cells, std::size_t begin,
                                                       std::size_t end, int neighbours, float limit,
                                                       float* d_mean) {
    return searchChunk<8>(map, planes, bounds, cells, begin, end, neighbours, limit, d_mean);
}
bool cpuHasAvx2() { return __builtin_cpu_supports("avx2"); }
SearchChunk searchOf(int lanes) { return lanes == 8 ? searchChunk8 : searchChunk4; }
#else
// Elsewhere (ARM: NEON has 4 lanes) only the 4-lane search runs.
bool cpuHasAvx2() { return false; }
SearchChunk searchOf(int) { return searchChunk4; }
#endif

}  // namespace

int neighbourSearchLanes(int requested) {
    if (requested == 4) return 4;
    return cpuHasAvx2() ? 8 : 4;
}

NeighbourDistances meanNeighbourDistances(const RangeMap& map, const CellIndices& cells,
                                          int neighbours, double max_search_mm, int threads,
                                          int lanes) {
    NeighbourDistances out;
    out.lanes = neighbourSearchLanes(lanes);
    thread_local Planes planes_buffer;  // core/scratch.h
    fillPlanes(map, cells, &planes_buffer);
    // A reference: the workers' lambdas would name their own thread's buffer.
    const Planes& planes = planes_buffer;
    const GridBounds bounds = gridBounds(map, cells);
    out.d_mean.resize(cells.size());
    // The cells in fixed chunks, each starting from the smallest window, so
    // the result does not depend on how many threads share the chunks.
    constexpr std::size_t kChunk = 4096;
    const std::size_t chunks = (cells.size() + kChunk - 1) / kChunk;
    std::vector<long long> chunk_candidates(chunks, 0);
    const SearchChunk search = searchOf(out.lanes);
    const float limit = static_cast<float>(max_search_mm);
    auto runChunk = [&](std::size_t chunk) {
        const std::size_t end = std::min(cells.size(), (chunk + 1) * kChunk);
        chunk_candidates[chunk] = search(map, planes, bounds, cells, chunk * kChunk, end,
                                         neighbours, limit, out.d_mean.data());
    };
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute(
        [&] { tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t i) { runChunk(i); }); });
    for (long long n : chunk_candidates) out.candidates += n;
    for (float d : out.d_mean) out.isolated += std::isinf(d) ? 1 : 0;
    out.ok = true;
    out.message = std::to_string(cells.size()) + " points, " + std::to_string(out.isolated) +
                  " isolated, " + std::to_string(out.lanes) + "-lane search";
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
