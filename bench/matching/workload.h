#pragma once
// The matching benchmarks' scenes: C separated clusters of parts drawn from T
// templates, rendered with the test-only part renderer (tests/matching). C = 13,
// T = 8 is the paper's workload (method.md §5); other sizes are for scaling.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/bench_timing.h"
#include "matching/match.h"
#include "part_scenes.h"

namespace pickcell::bench {

inline test::Part scaled(test::Part p, double s, const std::string& name) {
    auto h = p.height;
    p.height = [h, s](double x, double y) { return s * h(x / s, y / s); };
    p.radius *= s;
    p.name = name;
    return p;
}

// Up to 16 distinct parts; the first 8 are the paper workload's.
inline std::vector<test::Part> workloadParts(int n) {
    std::vector<test::Part> all = {test::box(30, 18, 10),
                                   test::cylinder(10, 12),
                                   test::lShape(),
                                   test::wedge(),
                                   test::pyramid(),
                                   scaled(test::box(30, 18, 10), 0.8, "box_s"),
                                   scaled(test::cylinder(10, 12), 0.75, "cylinder_s"),
                                   scaled(test::wedge(), 0.8, "wedge_s"),
                                   scaled(test::lShape(), 0.8, "l_s"),
                                   scaled(test::pyramid(), 0.8, "pyramid_s"),
                                   test::box(24, 12, 6),
                                   scaled(test::cylinder(10, 12), 1.2, "cylinder_l"),
                                   scaled(test::lShape(), 1.15, "l_l"),
                                   scaled(test::pyramid(), 1.2, "pyramid_l"),
                                   test::box(20, 20, 8),
                                   scaled(test::wedge(), 1.15, "wedge_l")};
    all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(n)));
    return all;
}

struct Workload {
    std::vector<test::Part> parts;
    std::vector<Template> templates;  // one per part, same order
    std::vector<test::Placed> placed;
    test::Scene scene;  // scene.clusters[c] is placed[c]'s visible cells
};

// `clusters` parts (part c % templates, random yaw from a fixed seed) on a grid of
// 4 columns `pitch_mm` apart, so the clusters are separated as after segmentation.
inline Workload makeWorkload(int clusters, int templates, double pitch_mm = 43.0) {
    const test::Sensor sensor;
    Workload w;
    w.parts = workloadParts(templates);
    for (std::size_t k = 0; k < w.parts.size(); ++k) {
        w.templates.push_back(
            test::makeTemplate(w.parts[k], static_cast<int>(k), sensor, 50 + static_cast<int>(k)));
    }
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> yaw(0, 2 * M_PI);
    const double half = pitch_mm / 2;
    for (int s = 0; s < clusters; ++s) {
        w.placed.push_back({s % templates, test::pose(yaw(rng), half + pitch_mm * (s % 4),
                                                      half + pitch_mm * (s / 4))});
    }
    const int grid_rows = (clusters + 3) / 4;
    const int rows = static_cast<int>(std::ceil(grid_rows * pitch_mm / sensor.y_spacing));
    const int cols = static_cast<int>(std::ceil(4 * pitch_mm / sensor.x_spacing));
    w.scene = test::render(w.parts, w.placed, rows, cols, 0.0, 0.0, sensor, 9);
    return w;
}

inline void poseError(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth, double& mm,
                      double& deg) {
    mm = (est.translation() - truth.translation()).norm();
    deg = Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle() * 180 / M_PI;
}

// matchClusters over the workload `repeats` times: the last result and the wall
// and CPU ms of every run.
struct TimedMatch {
    MatchResult result;
    std::vector<double> wall_ms, cpu_ms;
};
inline TimedMatch timedMatch(const Workload& w, const MatchingParams& params, int repeats) {
    TimedMatch out;
    for (int k = 0; k < repeats; ++k) {
        const auto start = Clock::now();
        const double cpu0 = processCpuMs();
        out.result = matchClusters(w.scene.map, w.scene.clusters, w.templates, params);
        out.wall_ms.push_back(msSince(start));
        out.cpu_ms.push_back(processCpuMs() - cpu0);
    }
    return out;
}

}  // namespace pickcell::bench
