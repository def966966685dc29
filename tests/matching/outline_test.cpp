// The fine ICP's outline term (matching/icp.cpp) on a part whose pose in the
// plane only its outline fixes: a flat-topped hexagonal prism without
// chamfers, like a nut seen from above. Its top constrains z, roll and pitch;
// x, y and yaw come from the footprint's outline alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "matching/match.h"
#include "part_scenes.h"

namespace pickcell {
namespace {

// Regular hexagon, `across` mm across flats, flats facing 0, 60 and 120 deg.
test::Part hexPrism(double across, double h) {
    return {"hex",
            [=](double x, double y) {
                for (int k = 0; k < 3; ++k) {
                    const double a = k * M_PI / 3;
                    if (std::abs(x * std::cos(a) + y * std::sin(a)) > across / 2) return test::kNaN;
                }
                return h;
            },
            across / std::sqrt(3.0), "c6:z"};
}

// Yaw error up to the 6-fold symmetry, deg.
double yawErrorDeg(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
    const Eigen::AngleAxisd d(truth.linear().transpose() * est.linear());
    const double yaw = std::remainder(d.angle() * d.axis().z() * 180 / M_PI, 60.0);
    return std::abs(yaw);
}

struct Errors {
    double max_deg = 0.0, max_mm = 0.0;
};

Errors alignAtYaws(bool outline) {
    const test::Sensor sensor;
    const test::Part part = hexPrism(24.0, 10.0);
    const Template tmpl = test::makeTemplate(part, 1, sensor, 7);
    MatchingParams params;
    params.fine_outline = outline;
    params.threads = 1;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> yaw(0.0, 2 * M_PI), jitter(-0.5, 0.5);
    Errors e;
    for (int k = 0; k < 8; ++k) {
        const test::Placed placed{0, test::pose(yaw(rng), 20 + jitter(rng), 20 + jitter(rng))};
        test::Scene scene = test::render({part}, {placed}, 200, 267, 0.0, 0.0, sensor, 100 + k);
        // The plate around it, seen: the outline is a seen edge all round.
        for (int r = 0; r < scene.map.rows(); ++r) {
            for (int c = 0; c < scene.map.cols(); ++c) {
                Point3f& p = scene.map.at(r, c);
                if (!p.valid()) p = {float(c * sensor.x_spacing), float(r * sensor.y_spacing), 0};
            }
        }
        const MatchResult m = matchClusters(scene.map, scene.clusters, {tmpl}, params);
        EXPECT_TRUE(m.ok) << m.message;
        if (m.picks.size() != 1) {
            ADD_FAILURE() << "scene " << k << ": " << m.clusters[0].reason;
            continue;
        }
        const Eigen::Isometry3d& T = m.picks[0].T_world_part;
        e.max_deg = std::max(e.max_deg, yawErrorDeg(T, placed.T_world_part));
        e.max_mm = std::max(
            e.max_mm,
            (T.translation().head<2>() - placed.T_world_part.translation().head<2>()).norm());
    }
    return e;
}

TEST(OutlineTerm, FixesTheYawOfAFlatTopFromItsOutline) {
    const Errors with = alignAtYaws(true);
    const Errors without = alignAtYaws(false);
    std::printf(
        "flat hexagon, 8 yaws: with the outline term max %.3f deg %.3f mm, without %.3f "
        "deg %.3f mm\n",
        with.max_deg, with.max_mm, without.max_deg, without.max_mm);
    EXPECT_LT(with.max_deg, 0.2);
    EXPECT_LT(with.max_mm, 0.05);
    EXPECT_LT(with.max_deg, without.max_deg);
}

}  // namespace
}  // namespace pickcell
