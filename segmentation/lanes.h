#pragma once
// Float lanes (GCC/Clang vector extensions) for the statistical filter's
// window search, and the order statistics it needs on a dense array of
// squared distances. W = 4 lanes is SSE on x86-64 (NEON on ARM), the
// baseline every x86-64 CPU has; W = 8 is one AVX2 register, used where the
// CPU has it (statistical_filter.cpp compiles that search for AVX2 and picks
// it at run time). Everything here is inlined into the search, so the 8-lane
// code only ever runs inside the AVX2-compiled function.
//
// Why: a cell's k nearest neighbours come from a window of ~35 cells (7 rows
// x 5 columns on the paper's grid). As nine 4-lane (five 8-lane) vectors,
// counting entries below a value, the largest entry below it and the sum of
// roots are a few vector operations each, without a data-dependent branch,
// where a scalar selection (nth_element) mispredicted on every other step.
// Every function returns the same for W = 4 and W = 8 (counts and order
// statistics are exact, rootSumBelow is an exact sum).
//
// NaN entries (cells outside the set, padding) take part in no comparison,
// so every function below ignores them. Arrays hold n lane vectors: W n floats.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#define PICKCELL_LANES_INLINE [[gnu::always_inline]] inline

namespace pickcell::lanes {

constexpr int kMaxWidth = 8;

template <int W>
struct Types {
    static_assert(W == 4 || W == 8, "4 or 8 lanes");
    typedef float Lanes __attribute__((vector_size(W * sizeof(float))));
    typedef int Mask __attribute__((vector_size(W * sizeof(int))));
    typedef double Half __attribute__((vector_size(W / 2 * sizeof(double))));
};
template <int W>
using Lanes = typename Types<W>::Lanes;
template <int W>
using Mask = typename Types<W>::Mask;

template <int W>
PICKCELL_LANES_INLINE Lanes<W> splat(float v) {
    return Lanes<W>{} + v;
}
template <int W>
PICKCELL_LANES_INLINE Lanes<W> load(const float* p) {  // unaligned
    Lanes<W> v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
template <int W>
PICKCELL_LANES_INLINE void store(float* p, Lanes<W> v) {
    std::memcpy(p, &v, sizeof v);
}

// Each lane's partner `Offset` lanes away within its group of 2 Offset lanes
// (Offset = half the lanes, ..., 2, 1): the steps of a horizontal reduction
// by shuffles (lane access would go through memory).
template <int Offset, class V>
PICKCELL_LANES_INLINE V swapped(V v) {
    constexpr int w = sizeof(V) / sizeof(v[0]);
    if constexpr (w == 2 && Offset == 1) return __builtin_shufflevector(v, v, 1, 0);
    if constexpr (w == 4 && Offset == 2) return __builtin_shufflevector(v, v, 2, 3, 0, 1);
    if constexpr (w == 4 && Offset == 1) return __builtin_shufflevector(v, v, 1, 0, 3, 2);
    if constexpr (w == 8 && Offset == 4)
        return __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3);
    if constexpr (w == 8 && Offset == 2)
        return __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5);
    if constexpr (w == 8 && Offset == 1)
        return __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6);
}
// f over every lane, the result in lane 0.
template <class V, class F>
PICKCELL_LANES_INLINE V reduce(V v, F f) {
    constexpr int w = sizeof(V) / sizeof(v[0]);
    if constexpr (w >= 8) v = f(v, swapped<4>(v));
    if constexpr (w >= 4) v = f(v, swapped<2>(v));
    return f(v, swapped<1>(v));
}
template <class V>
PICKCELL_LANES_INLINE auto sum(V v) {
    return reduce(v, [](V a, V b) { return a + b; })[0];
}
template <class V>
PICKCELL_LANES_INLINE float max(V v) {
    return reduce(v, [](V a, V b) { return a > b ? a : b; })[0];
}
template <class V>
PICKCELL_LANES_INLINE float min(V v) {
    return reduce(v, [](V a, V b) { return a < b ? a : b; })[0];
}

// One pass: the number of entries <= `reach` and, around `guess`, the number
// of entries <= it, the largest of those and the smallest entry above it.
struct Survey {
    float guess = 0.0f;
    std::size_t within_reach = 0, at_most_guess = 0;
    float largest_at_most = -std::numeric_limits<float>::infinity();
    float smallest_above = std::numeric_limits<float>::infinity();
};
template <int W>
PICKCELL_LANES_INLINE Survey survey(const float* d, std::size_t n, float reach, float guess) {
    const Lanes<W> vr = splat<W>(reach), vg = splat<W>(guess);
    const Lanes<W> low = splat<W>(-std::numeric_limits<float>::infinity()), high = -low;
    Mask<W> cr = {}, cg = {};
    Lanes<W> lo = low, hi = high;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes<W> x = load<W>(d + W * i);
        cr -= x <= vr;  // true is -1
        const Mask<W> in = x <= vg;
        cg -= in;
        const Lanes<W> y = in ? x : low, z = x > vg ? x : high;
        lo = y > lo ? y : lo;
        hi = z < hi ? z : hi;
    }
    return {guess, static_cast<std::size_t>(sum(cr)), static_cast<std::size_t>(sum(cg)), max(lo),
            min(hi)};
}

// The two largest over the lanes of per-lane pairs (a0 >= a1), as a multiset:
// each step merges every lane's pair with its partner lane's.
template <int Offset, class V>
PICKCELL_LANES_INLINE void mergePairs(V& a0, V& a1) {
    const V b0 = swapped<Offset>(a0), b1 = swapped<Offset>(a1);
    const V low0 = a0 < b0 ? a0 : b0, high1 = a1 > b1 ? a1 : b1;
    a0 = a0 > b0 ? a0 : b0;
    a1 = low0 > high1 ? low0 : high1;
}
template <class V>
PICKCELL_LANES_INLINE void largestTwo(V a0, V a1, float* first, float* second) {
    if constexpr (sizeof(V) / sizeof(a0[0]) == 8) mergePairs<4>(a0, a1);
    mergePairs<2>(a0, a1);
    mergePairs<1>(a0, a1);
    *first = a0[0];
    *second = a1[0];
}

// Number of entries < v and the two largest of them (a multiset; -inf if none).
struct Below {
    std::size_t count = 0;
    float largest[2] = {-std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
};
template <int W>
PICKCELL_LANES_INLINE Below below(const float* d, std::size_t n, float v) {
    const Lanes<W> vv = splat<W>(v), none = splat<W>(-std::numeric_limits<float>::infinity());
    Mask<W> c = {};
    Lanes<W> m0 = none, m1 = none;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes<W> x = load<W>(d + W * i);
        const Mask<W> in = x < vv;
        c -= in;
        const Lanes<W> y = in ? x : none, y_low = y < m0 ? y : m0;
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
template <int W>
PICKCELL_LANES_INLINE Above above(const float* d, std::size_t n, float v) {
    // The two smallest are the negated two largest of the negated entries.
    const Lanes<W> vv = splat<W>(v), none = splat<W>(-std::numeric_limits<float>::infinity());
    Mask<W> c = {};
    Lanes<W> m0 = none, m1 = none;
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes<W> x = load<W>(d + W * i);
        c -= x <= vv;
        const Lanes<W> y = x > vv ? -x : none, y_low = y < m0 ? y : m0;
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
template <int W>
PICKCELL_LANES_INLINE double rootSumBelow(const float* d, std::size_t n, float v) {
    typedef typename Types<W>::Half Half;
    const Lanes<W> vv = splat<W>(v), zero = {};
    Half lo = {}, hi = {};
    for (std::size_t i = 0; i < n; ++i) {
        const Lanes<W> x = load<W>(d + W * i);
        const Lanes<W> y = x < vv ? x : zero;
        Lanes<W> root;
        for (int l = 0; l < W; ++l) root[l] = std::sqrt(y[l]);
        if constexpr (W == 8) {
            lo += __builtin_convertvector(__builtin_shufflevector(root, root, 0, 1, 2, 3), Half);
            hi += __builtin_convertvector(__builtin_shufflevector(root, root, 4, 5, 6, 7), Half);
        } else {
            lo += __builtin_convertvector(__builtin_shufflevector(root, root, 0, 1), Half);
            hi += __builtin_convertvector(__builtin_shufflevector(root, root, 2, 3), Half);
        }
    }
    return sum(lo + hi);
}

// The k-th smallest entry (k >= 1; at least k entries are not NaN) and the
// number of entries below it, walking the distinct values from the survey's
// guess, the previous cell's answer: on a smooth surface it is within a few
// values of the new one, so one or two passes decide it (a guess further off
// is first rescaled). After `steps` values one selection over the entries
// (copied to `scratch`, room for W n) runs instead.
struct Kth {
    float value = 0.0f;
    std::size_t below = 0;
};
template <int W>
PICKCELL_LANES_INLINE Kth kthSmallest(const float* d, std::size_t n, std::size_t k, Survey around,
                                      int steps, float* scratch) {
    // A guess far off (a run's first cell, a chunk's): on a surface the number of
    // entries within a squared distance grows about linearly with it (a disc's
    // area), so a guess scaled by k / count lands within a few values.
    for (int rescale = 0; rescale < 2; ++rescale) {
        const long e = static_cast<long>(around.at_most_guess) - static_cast<long>(k);
        if (std::abs(e) <= steps / 2) break;
        const float guess =
            around.at_most_guess > 1
                ? around.guess * static_cast<float>(k) / static_cast<float>(around.at_most_guess)
                : around.smallest_above * static_cast<float>(k);
        around = survey<W>(d, n, guess, guess);
    }
    if (around.at_most_guess >= k) {
        // Down: v has >= k entries <= it; it is the k-th once fewer lie below.
        // Each pass also sees the next value down, decided at once if single.
        float v = around.largest_at_most;
        for (int s = 0; s < steps; ++s) {
            const Below b = below<W>(d, n, v);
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
            const Above a = above<W>(d, n, v);
            if (a.at_most >= k) return {v, at_most_u};
            const bool single = a.smallest[0] < a.smallest[1];
            if (single && a.at_most + 1 >= k) return {a.smallest[0], a.at_most};
            at_most_u = single ? a.at_most + 1 : a.at_most;
            v = single ? a.smallest[1] : a.smallest[0];
        }
    }
    const std::size_t m =
        static_cast<std::size_t>(std::remove_if(scratch, std::copy(d, d + W * n, scratch),
                                                [](float x) { return std::isnan(x); }) -
                                 scratch);
    std::nth_element(scratch, scratch + (k - 1), scratch + m);
    const float v = scratch[k - 1];
    return {v, below<W>(d, n, v).count};
}

}  // namespace pickcell::lanes

#undef PICKCELL_LANES_INLINE
