#pragma once
// Four-float lanes (GCC/Clang vector extensions: SSE on x86-64, NEON on ARM)
// for the statistical filter's window search, and the order statistics it
// needs on a dense array of squared distances.
//
// Why: a cell's k nearest neighbours come from a window of ~35 cells (7 rows
// x 5 columns on the paper's grid). As nine lane vectors, counting entries
// below a value, the largest entry below it and the sum of roots are a few
// vector operations each, without a data-dependent branch, where a scalar
// selection (nth_element) mispredicted on every other step.
//
// NaN entries (cells outside the set, padding) take part in no comparison,
// so every function below ignores them. Arrays hold n lane vectors: 4n floats.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

namespace pickcell::lanes {

constexpr int kWidth = 4;
typedef float Lanes __attribute__((vector_size(kWidth * sizeof(float))));
typedef int LaneMask __attribute__((vector_size(kWidth * sizeof(int))));

inline Lanes splat(float v) { return Lanes{} + v; }
inline Lanes load(const float* p) {  // unaligned
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store(float* p, Lanes v) { std::memcpy(p, &v, sizeof v); }

// Horizontal reductions by two shuffles (lane access would go through memory).
inline int sum(LaneMask v) {
    v += __builtin_shufflevector(v, v, 2, 3, 0, 1);
    v += __builtin_shufflevector(v, v, 1, 0, 3, 2);
    return v[0];
}
inline float max(Lanes v) {
    Lanes w = __builtin_shufflevector(v, v, 2, 3, 0, 1);
    v = w > v ? w : v;
    w = __builtin_shufflevector(v, v, 1, 0, 3, 2);
    v = w > v ? w : v;
    return v[0];
}
inline float min(Lanes v) {
    Lanes w = __builtin_shufflevector(v, v, 2, 3, 0, 1);
    v = w < v ? w : v;
    w = __builtin_shufflevector(v, v, 1, 0, 3, 2);
    v = w < v ? w : v;
    return v[0];
}

// One pass: the number of entries <= `reach` and, around `guess`, the number
// of entries <= it, the largest of those and the smallest entry above it.
struct Survey {
    float guess = 0.0f;
    std::size_t within_reach = 0, at_most_guess = 0;
    float largest_at_most = -std::numeric_limits<float>::infinity();
    float smallest_above = std::numeric_limits<float>::infinity();
};
inline Survey survey(const float* d, std::size_t n, float reach, float guess) {
    const Lanes vr = splat(reach), vg = splat(guess);
    const Lanes low = splat(-std::numeric_limits<float>::infinity()), high = -low;
    LaneMask cr = {}, cg = {};
    Lanes lo = low, hi = high;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes x = load(d + kWidth * i);
        cr -= x <= vr;  // true is -1
        const LaneMask in = x <= vg;
        cg -= in;
        const Lanes y = in ? x : low, z = x > vg ? x : high;
        lo = y > lo ? y : lo;
        hi = z < hi ? z : hi;
    }
    return {guess, static_cast<std::size_t>(sum(cr)), static_cast<std::size_t>(sum(cg)), max(lo),
            min(hi)};
}

// The two largest over the lanes of per-lane pairs (a0 >= a1), as a multiset:
// each step merges every lane's pair with another lane's.
inline void largestTwo(Lanes a0, Lanes a1, float* first, float* second) {
    for (int step = 0; step < 2; ++step) {
        const Lanes b0 = step == 0 ? __builtin_shufflevector(a0, a0, 2, 3, 0, 1)
                                   : __builtin_shufflevector(a0, a0, 1, 0, 3, 2);
        const Lanes b1 = step == 0 ? __builtin_shufflevector(a1, a1, 2, 3, 0, 1)
                                   : __builtin_shufflevector(a1, a1, 1, 0, 3, 2);
        const Lanes low0 = a0 < b0 ? a0 : b0, high1 = a1 > b1 ? a1 : b1;
        a0 = a0 > b0 ? a0 : b0;
        a1 = low0 > high1 ? low0 : high1;
    }
    *first = a0[0];
    *second = a1[0];
}

// Number of entries < v and the two largest of them (a multiset; -inf if none).
struct Below {
    std::size_t count = 0;
    float largest[2] = {-std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
};
inline Below below(const float* d, std::size_t n, float v) {
    const Lanes vv = splat(v), none = splat(-std::numeric_limits<float>::infinity());
    LaneMask c = {};
    Lanes m0 = none, m1 = none;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes x = load(d + kWidth * i);
        const LaneMask in = x < vv;
        c -= in;
        const Lanes y = in ? x : none, y_low = y < m0 ? y : m0;
        m1 = y_low > m1 ? y_low : m1;
        m0 = y > m0 ? y : m0;
    }
    Below b;
    b.count = static_cast<std::size_t>(sum(c));
    largestTwo(m0, m1, &b.largest[0], &b.largest[1]);
    return b;
}

// Number of entries <= v and the two smallest entries > v (+inf if none).
struct Above {
    std::size_t at_most = 0;
    float smallest[2] = {std::numeric_limits<float>::infinity(),
                         std::numeric_limits<float>::infinity()};
};
inline Above above(const float* d, std::size_t n, float v) {
    // The two smallest are the negated two largest of the negated entries.
    const Lanes vv = splat(v), none = splat(-std::numeric_limits<float>::infinity());
    LaneMask c = {};
    Lanes m0 = none, m1 = none;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes x = load(d + kWidth * i);
        c -= x <= vv;
        const Lanes y = x > vv ? -x : none, y_low = y < m0 ? y : m0;
        m1 = y_low > m1 ? y_low : m1;
        m0 = y > m0 ? y : m0;
    }
    Above a;
    a.at_most = static_cast<std::size_t>(sum(c));
    largestTwo(m0, m1, &a.smallest[0], &a.smallest[1]);
    a.smallest[0] = -a.smallest[0];
    a.smallest[1] = -a.smallest[1];
    return a;
}

// Sum of sqrt(entry) over the entries < v, in double. The roots are floats
// (24-bit significands); while the nonzero ones span less than 2^20 in
// magnitude (neighbour distances of one window do, short of points 1e-6 apart),
// a double sum of a few hundred of them is exact, so it does not depend on the
// order of the entries.
inline double rootSumBelow(const float* d, std::size_t n, float v) {
    typedef double Doubles __attribute__((vector_size(2 * sizeof(double))));
    const Lanes vv = splat(v), zero = {};
    Doubles lo = {}, hi = {};
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes x = load(d + kWidth * i);
        const Lanes y = x < vv ? x : zero;
        Lanes root;
        for (int l = 0; l < kWidth; ++l) root[l] = std::sqrt(y[l]);
        lo += __builtin_convertvector(__builtin_shufflevector(root, root, 0, 1), Doubles);
        hi += __builtin_convertvector(__builtin_shufflevector(root, root, 2, 3), Doubles);
    }
    lo += hi;
    return lo[0] + lo[1];
}

// The k-th smallest entry (k >= 1; at least k entries are not NaN) and the
// number of entries below it, walking the distinct values from the survey's
// guess, the previous cell's answer: on a smooth surface it is within a few
// values of the new one, so one or two passes decide it (a guess further off
// is first rescaled). After `steps` values one selection over the entries
// (copied to `scratch`, room for 4n) runs instead.
struct Kth {
    float value = 0.0f;
    std::size_t below = 0;
};
inline Kth kthSmallest(const float* d, std::size_t n, std::size_t k, Survey around, int steps,
                       float* scratch) {
    // A guess far off (a run's first cell, a chunk's): on a surface the number of
    // entries within a squared distance grows about linearly with it (a disc's
    // area), so a guess scaled by k / count lands within a few values.
    for (int rescale = 0; rescale < 2; ++rescale) {
        const long e = static_cast<long>(around.at_most_guess) - static_cast<long>(k);
        if (std::abs(e) <= steps / 2) break;
        const float guess = around.at_most_guess > 1
                                ? around.guess * static_cast<float>(k) /
                                      static_cast<float>(around.at_most_guess)
                                : around.smallest_above * static_cast<float>(k);
        around = survey(d, n, guess, guess);
    }
    if (around.at_most_guess >= k) {
        // Down: v has >= k entries <= it; it is the k-th once fewer lie below.
        // Each pass also sees the next value down, decided at once if single.
        float v = around.largest_at_most;
        for (int s = 0; s < steps; ++s) {
            const Below b = below(d, n, v);
            if (b.count < k) return {v, b.count};
            const bool single = b.largest[1] < b.largest[0];
            if (single && b.count - 1 < k) return {b.largest[0], b.count - 1};
            v = single ? b.largest[1] : b.largest[0];
        }
    } else {
        // Up: fewer than k entries are <= u, v is the next larger entry; v is
        // the k-th once k are <= it, and the entries below it are those <= u.
        // Each pass also sees the value after v, decided at once if single.
        std::size_t at_most_u = around.at_most_guess;
        float v = around.smallest_above;
        for (int s = 0; s < steps; ++s) {
            const Above a = above(d, n, v);
            if (a.at_most >= k) return {v, at_most_u};
            const bool single = a.smallest[0] < a.smallest[1];
            if (single && a.at_most + 1 >= k) return {a.smallest[0], a.at_most};
            at_most_u = single ? a.at_most + 1 : a.at_most;
            v = single ? a.smallest[1] : a.smallest[0];
        }
    }
    const std::size_t m = static_cast<std::size_t>(
        std::remove_if(scratch, std::copy(d, d + kWidth * n, scratch),
                       [](float x) { return std::isnan(x); }) -
        scratch);
    std::nth_element(scratch, scratch + (k - 1), scratch + m);
    const float v = scratch[k - 1];
    return {v, below(d, n, v).count};
}

}  // namespace pickcell::lanes
