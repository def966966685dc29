#pragma once
// Seeded synthetic bin scenes for the segmentation benchmark: a slightly tilted
// plate and parts (rotated boxes, discs, domes), some lying on others, with
// sensor noise, laser shadows and dropouts, on the paper's grid (6 points/mm in
// x, 10 profiles/mm in y).
#include <algorithm>
#include <cmath>
#include <random>

#include "core/range_map.h"

namespace pickcell::bench {

struct SceneSpec {
    int rows = 1230, cols = 720;
    double dx = 1.0 / 6.0, dy = 0.1;  // mm
    int parts = 16;
    double noise = 0.02;    // Gaussian z noise, mm
    double dropout = 0.01;  // random missing cells
    uint32_t seed = 1;
};

inline double plateZ(double x, double y) { return 0.002 * x - 0.001 * y; }

// The scan of the scene and, in *empty, the same plate without parts.
inline RangeMap syntheticScene(const SceneSpec& s, RangeMap* empty) {
    std::mt19937 rng(s.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, s.noise);
    const double width = s.cols * s.dx, height = s.rows * s.dy;
    std::vector<double> top(static_cast<std::size_t>(s.rows) * s.cols, 0.0);  // above plate
    for (int k = 0; k < s.parts; ++k) {
        const int kind = k % 3;  // box, disc, dome
        const double size = 8.0 + 14.0 * u(rng), aspect = 0.3 + 0.7 * u(rng);
        const double cx = size + u(rng) * (width - 2 * size);
        const double cy = size + u(rng) * (height - 2 * size);
        const double angle = u(rng) * M_PI, thick = 3.0 + 7.0 * u(rng);
        const double ca = std::cos(angle), sa = std::sin(angle);
        const int c0 = std::max(0, static_cast<int>((cx - size) / s.dx));
        const int c1 = std::min(s.cols - 1, static_cast<int>((cx + size) / s.dx));
        const int r0 = std::max(0, static_cast<int>((cy - size) / s.dy));
        const int r1 = std::min(s.rows - 1, static_cast<int>((cy + size) / s.dy));
        // A part rests on whatever is highest under its footprint (stacking).
        double base = 0.0;
        std::vector<std::pair<std::size_t, double>> cells;
        for (int r = r0; r <= r1; ++r) {
            for (int c = c0; c <= c1; ++c) {
                const double x = c * s.dx - cx, y = r * s.dy - cy;
                const double a = ca * x + sa * y, b = (-sa * x + ca * y) / aspect;
                const double h = size / 2;
                double z = -1.0;
                if (kind == 0 && std::abs(a) < h && std::abs(b) < h) z = thick;
                if (kind == 1 && std::hypot(x, y) < h) z = thick;
                if (kind == 2 && std::hypot(x, y) < h) {
                    z = thick * std::sqrt(1.0 - std::pow(std::hypot(x, y) / h, 2));
                }
                if (z <= 0.0) continue;
                const std::size_t i = static_cast<std::size_t>(r) * s.cols + c;
                base = std::max(base, top[i]);
                cells.emplace_back(i, z);
            }
        }
        for (const auto& [i, z] : cells) top[i] = std::max(top[i], base + z);
    }
    RangeMap map(s.rows, s.cols);
    *empty = RangeMap(s.rows, s.cols);
    for (int r = 0; r < s.rows; ++r) {
        // Laser at 45° along +x: a cell is in shadow if an earlier cell of the row is
        // higher than this one by more than their x distance.
        double shadow = -1e9;
        for (int c = 0; c < s.cols; ++c) {
            const std::size_t i = static_cast<std::size_t>(r) * s.cols + c;
            const double x = c * s.dx, y = r * s.dy, z = top[i];
            shadow = std::max(shadow - s.dx, z);
            const bool drop = u(rng) < s.dropout;
            const float zn = static_cast<float>(plateZ(x, y) + noise(rng));
            if (!drop) (*empty)[i] = {static_cast<float>(x), static_cast<float>(y), zn};
            if (drop || z < shadow - 1e-9) continue;
            map[i] = {static_cast<float>(x), static_cast<float>(y), zn + static_cast<float>(z)};
        }
    }
    map.grid = empty->grid = {0.0, s.dx, 0.0, s.dy};
    return map;
}

}  // namespace pickcell::bench
