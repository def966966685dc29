#pragma once
// Small seeded range maps for the segmentation tests.
#include <cmath>
#include <random>

#include "core/range_map.h"

namespace pickcell::test {

struct RandomGridSpec {
    int rows = 30, cols = 40;
    double dx = 0.2, dy = 0.12;  // nominal spacing, mm (anisotropic like a laser scan)
    double jitter = 0.03;        // uniform +- on each cell's own x and y, mm
    double hole_ratio = 0.15;    // share of missing cells
    int blobs = 6;               // raised discs of random height on a noisy floor
    double noise = 0.05;         // uniform +- on z, mm
    bool mirrored_x = false;     // x decreasing with the column
    uint32_t seed = 1;
};

// Jittered grid, random holes, a few flat-topped discs at random heights: a mix of
// dense surfaces, steps and gaps, which is what the window searches must survive.
inline RangeMap randomGrid(const RandomGridSpec& s) {
    std::mt19937 rng(s.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    struct Blob {
        double r, c, radius, z;
    };
    std::vector<Blob> blobs;
    for (int b = 0; b < s.blobs; ++b) {
        blobs.push_back({u(rng) * s.rows, u(rng) * s.cols, 2.0 + u(rng) * 6.0, 0.3 + u(rng) * 3.0});
    }
    RangeMap map(s.rows, s.cols);
    for (int r = 0; r < s.rows; ++r) {
        for (int c = 0; c < s.cols; ++c) {
            const double hole = u(rng);
            const double jx = (u(rng) - 0.5) * 2 * s.jitter, jy = (u(rng) - 0.5) * 2 * s.jitter;
            double z = (u(rng) - 0.5) * 2 * s.noise;
            for (const Blob& b : blobs) {
                if (std::hypot(r - b.r, c - b.c) < b.radius) z = std::max(z, b.z + z);
            }
            if (hole < s.hole_ratio) continue;
            Point3f& p = map.at(r, c);
            p.x = static_cast<float>((s.mirrored_x ? s.cols - 1 - c : c) * s.dx + jx);
            p.y = static_cast<float>(r * s.dy + jy);
            p.z = static_cast<float>(z);
        }
    }
    map.grid = {0.0, s.dx, 0.0, s.dy};
    return map;
}

// Flat rectangle of cells [r0, r1] x [c0, c1] at height z on a square grid.
inline void fillBox(RangeMap& map, int r0, int r1, int c0, int c1, float z, float spacing = 0.1f) {
    for (int r = r0; r <= r1; ++r) {
        for (int c = c0; c <= c1; ++c) map.at(r, c) = {c * spacing, r * spacing, z};
    }
}

}  // namespace pickcell::test

namespace pickcell::test {

// A flat-topped part occupying cells [r0, r1] x [c0, c1], `height` above the plate.
struct Part {
    int r0, r1, c0, c1;
    float height;
};

// Tilted plate (z = 5 + 0.01 x - 0.005 y) on a 0.2 x 0.15 mm grid with Gaussian
// noise; later parts are drawn over earlier ones (a part lying on another).
// truth[i] = index of the part seen at cell i, -1 for the plate.
inline RangeMap partScene(int rows, int cols, const std::vector<Part>& parts, uint32_t seed,
                          std::vector<int>* truth) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    RangeMap map(rows, cols);
    truth->assign(map.size(), -1);
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
            const float x = c * 0.2f, y = r * 0.15f;
            float z = 5.0f + 0.01f * x - 0.005f * y;
            for (std::size_t k = 0; k < parts.size(); ++k) {
                const Part& p = parts[k];
                if (r >= p.r0 && r <= p.r1 && c >= p.c0 && c <= p.c1) {
                    z = 5.0f + 0.01f * x - 0.005f * y + p.height;
                    (*truth)[map.index(r, c)] = static_cast<int>(k);
                }
            }
            map.at(r, c) = {x, y, z + noise(rng)};
        }
    }
    return map;
}

// The plate under partScene: same plane, no parts.
inline RangeMap emptyPlate(int rows, int cols, uint32_t seed) {
    std::vector<int> truth;
    return partScene(rows, cols, {}, seed, &truth);
}

}  // namespace pickcell::test
