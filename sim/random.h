#pragma once
// Counter-based random numbers: a draw is a hash of (seed, i, j, purpose),
// so results do not depend on thread count, evaluation order or the
// standard library's distributions (std::uniform_real_distribution is not
// specified bit for bit).
#include <cstdint>

namespace pickcell::sim {

// SplitMix64 finaliser: a bijective avalanche hash of 64 bits.
inline uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

// Uniform in [0, 1) with 53 random bits.
inline double uniform(uint64_t seed, int64_t i, int64_t j, uint64_t purpose) {
    const uint64_t key = mix64(seed ^ mix64(static_cast<uint64_t>(i) * 0x100000001b3ull ^
                                            mix64(static_cast<uint64_t>(j) + (purpose << 48))));
    return static_cast<double>(key >> 11) * 0x1.0p-53;
}

}  // namespace pickcell::sim
