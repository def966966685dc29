#pragma once
// Timing helpers the benchmarks share.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

namespace pickcell::bench {

using Clock = std::chrono::steady_clock;

// Wall-clock ms since `start`.
inline double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Process CPU time, ms: on a shared machine wall time also counts other
// processes' turns; CPU time counts only this work (summed over threads).
inline double processCpuMs() { return 1000.0 * std::clock() / CLOCKS_PER_SEC; }

// The middle value (the upper one of an even count); NaN when empty.
inline double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

}  // namespace pickcell::bench
