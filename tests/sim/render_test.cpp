// The sensor model against analytic surfaces and shadow geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim_fixture.h"

namespace pickcell::sim {
namespace {

using testing::pose;
using testing::rawToZ;

// A 40 x 25 x 12 mm box with x in [55.1, 95.1], y in [20.05, 45.05] and a
// 10 x 40 mm pin lying along y at x = 25, y in [40, 80]. Edges sit between
// grid lines (0.2 mm grid) so every cell is unambiguously on one surface.
class KnownScene : public ::testing::Test {
  protected:
    void SetUp() override {
        scene = testing::emptyScene();
        scene.parts.push_back({"box", pose(75.1, 32.55, 6.0)});
        scene.parts.push_back({"pin", pose(25.0, 60.0, 5.0, 90.0)});
        sensor = idealSensor(testing::smallSensor());
    }

    double analyticZ(double x, double y) const {
        if (x > 55.1 && x < 95.1 && y > 20.05 && y < 45.05) return 12.0;
        const double dx = x - 25.0;
        if (std::abs(dx) < 5.0 && y > 40.0 && y < 80.0) return 5.0 + std::sqrt(25.0 - dx * dx);
        return 0.0;
    }
    // Cells within 1 mm of the pin's chamfered ends or of an outline are
    // left out of the cell-by-cell check (the analytic model ignores chamfers).
    bool nearEdge(double x, double y) const {
        const bool pin_x = std::abs(x - 25.0) < 5.3;
        return (pin_x && (std::abs(y - 40.0) < 1.0 || std::abs(y - 80.0) < 1.0));
    }

    const PartLibrary library = PartLibrary::standard();
    Scene scene;
    SensorParams sensor;
};

TEST_F(KnownScene, RangeValuesMatchTheAnalyticSurfaceWithinQuantisation) {
    const RenderResult out = render(scene, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const Recording& rec = out.recording;
    const double tol = sensor.z_scale_mm / 2 + 2e-3;  // half a count + tessellation
    int checked = 0, on_box = 0, on_pin = 0;
    for (int r = 0; r < rec.rows; ++r) {
        for (int c = 0; c < rec.cols; ++c) {
            const double z = rawToZ(rec, r, c);
            if (std::isnan(z)) continue;
            const double x = rec.sensor_to_world.x.apply(c), y = rec.row_info[r].y_mm;
            if (nearEdge(x, y)) continue;
            const double expected = analyticZ(x, y);
            ASSERT_NEAR(z, expected, tol)
                << "cell (" << r << ", " << c << ") x " << x << " y " << y;
            ++checked;
            on_box += expected == 12.0;
            on_pin += expected > 0.0 && expected < 12.0;
        }
    }
    EXPECT_GT(checked, 150000);
    EXPECT_GT(on_box, 24000);  // 200 x 125 cells, less nothing: the top is fully seen
    EXPECT_GT(on_pin, 8000);
}

TEST_F(KnownScene, CameraOcclusionLiesInFrontOfTheBoxAlongMinusY) {
    const RenderResult out = render(scene, library, sensor, 1);
    ASSERT_TRUE(out.ok);
    // Seen from the camera at 45 deg towards +y, the 12 mm box hides the plate
    // for 12 tan(45 deg) = 12 mm before its front face y = 20.05.
    int hidden = 0, seen_before = 0, missing_before = 0;
    for (int r = 0; r < out.recording.rows; ++r) {
        const double y = out.recording.row_info[r].y_mm;
        for (int c = 0; c < out.recording.cols; ++c) {
            const double x = out.recording.sensor_to_world.x.apply(c);
            if (x < 56 || x > 94) continue;
            const bool missing = std::isnan(rawToZ(out.recording, r, c));
            if (y > 8.05 + 0.3 && y < 20.05 - 0.1) {
                EXPECT_TRUE(missing) << "x " << x << " y " << y;
                hidden += missing;
                EXPECT_EQ(out.truth.label(r, c), kLabelMissing);
            }
            if (y > 2 && y < 8.05 - 0.3) {
                seen_before += !missing;
                missing_before += missing;
            }
        }
    }
    EXPECT_GT(hidden, 11000);
    EXPECT_GT(seen_before, 5000);  // the plate before the band is seen...
    EXPECT_EQ(missing_before, 0);  // ...all of it
}

TEST_F(KnownScene, LaserShadowLiesBesideTheBoxAwayFromTheLaser) {
    const RenderResult out = render(scene, library, sensor, 1);
    ASSERT_TRUE(out.ok);
    // The fan starts at x = 50, 300 mm up: the plate beside the +x face is dark
    // up to x = (300 * 95.1 - 50 * 12) / (300 - 12) = 96.979 mm.
    const double x_end = (300 * 95.1 - 50 * 12) / 288.0;
    int dark = 0;
    for (int r = 0; r < out.recording.rows; ++r) {
        const double y = out.recording.row_info[r].y_mm;
        if (y < 21 || y > 44) continue;
        for (int c = 0; c < out.recording.cols; ++c) {
            const double x = out.recording.sensor_to_world.x.apply(c);
            const bool missing = std::isnan(rawToZ(out.recording, r, c));
            if (x > 95.1 && x < x_end - 0.05) {
                EXPECT_TRUE(missing) << "x " << x << " y " << y;
                dark += missing;
            }
            if (x > x_end + 0.05 && x < 99.5) {
                EXPECT_FALSE(missing) << "x " << x << " y " << y;
            }
            if (x > 50.5 && x < 55.0) {  // the side facing the laser is lit
                EXPECT_FALSE(missing) << "x " << x << " y " << y;
            }
        }
    }
    EXPECT_GT(dark, 100);
}

// The box seen straight down with no sensor: every grid cell inside its
// 40 x 25 mm top, at its height, shadows and occlusion notwithstanding.
TEST_F(KnownScene, TopSilhouetteIsTheWholeTopAtItsHeight) {
    const RenderResult out = render(scene, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const pickcell::RangeMap map = pickcell::toRangeMap(out.recording);
    const std::vector<Eigen::Vector3f> top =
        topSilhouette(library.at("box"), scene.parts[0].T_world_part, map);
    int inside = 0;
    for (int r = 0; r < map.rows(); ++r) {
        const double y = map.row_info[r].y_mm;
        for (int c = 0; c < map.cols(); ++c) {
            const double x = map.grid.x_origin_mm + c * map.grid.x_spacing_mm;
            inside += analyticZ(x, y) == 12.0 ? 1 : 0;
        }
    }
    ASSERT_GT(inside, 1000);
    EXPECT_EQ(static_cast<int>(top.size()), inside);
    for (const Eigen::Vector3f& p : top) {
        ASSERT_NEAR(p.z(), 12.0, 1e-3);
        ASSERT_EQ(analyticZ(p.x(), p.y()), 12.0) << p.transpose();
    }
}

// The rest of the box's surface: samples on its flanks and underside, none
// on its top (the silhouette holds that), no face point farther than 1.6 spacings from
// any point of those faces (sim/render.cpp says why).
TEST_F(KnownScene, SurfaceUnderTopSamplesTheFlanksAndUndersideOnly) {
    const RenderResult out = render(scene, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const pickcell::RangeMap map = pickcell::toRangeMap(out.recording);
    const Eigen::Isometry3d& T = scene.parts[0].T_world_part;
    const std::vector<Eigen::Vector3f> top = topSilhouette(library.at("box"), T, map);
    const double spacing = 0.3;
    const std::vector<Eigen::Vector3f> body =
        surfaceUnderTop(library.at("box"), T, map, top, spacing);
    auto on = [](double v, double face) { return std::abs(v - face) < 1e-3; };
    int bottom = 0, flanks = 0;
    for (const Eigen::Vector3f& p : body) {
        const bool flank =
            on(p.x(), 55.1) || on(p.x(), 95.1) || on(p.y(), 20.05) || on(p.y(), 45.05);
        // On the box and never its top: its flanks (up to their rim where a
        // cell's centre misses the top) and its underside.
        ASSERT_TRUE(flank || on(p.z(), 0.0)) << p.transpose();
        bottom += on(p.z(), 0.0) ? 1 : 0;
        flanks += flank ? 1 : 0;
    }
    // Flanks up to 0.5 mm under the top, and the underside, over spacing^2.
    const double area = 2 * (40 + 25) * 11.5 + 40 * 25;
    EXPECT_GT(body.size(), 0.5 * area / (spacing * spacing));
    EXPECT_LT(body.size(), 3.0 * area / (spacing * spacing));
    EXPECT_GT(bottom, 0);
    EXPECT_GT(flanks, 0);
    // No hole: probes on the underside and on a flank.
    for (double x = 56.0; x < 95.0; x += 3.7) {
        for (const Eigen::Vector3f& probe :
             {Eigen::Vector3f(x, 30.0f, 0.0f), Eigen::Vector3f(x, 20.05f, 6.3f)}) {
            double nearest = 1e9;
            for (const Eigen::Vector3f& p : body)
                nearest = std::min(nearest, double((p - probe).norm()));
            EXPECT_LE(nearest, 1.6 * spacing) << probe.transpose();
        }
    }
}

TEST_F(KnownScene, SameSeedGivesIdenticalBytesAndAnotherSeedDoesNot) {
    const SensorParams noisy = testing::smallSensor();  // every imperfection on
    const RenderResult a = render(scene, library, noisy, 7);
    const RenderResult b = render(scene, library, noisy, 7);
    const RenderResult c = render(scene, library, noisy, 8);
    ASSERT_TRUE(a.ok && b.ok && c.ok);
    EXPECT_EQ(a.recording.raw, b.recording.raw);
    EXPECT_EQ(a.truth.labels, b.truth.labels);
    EXPECT_EQ(rawChecksum(a.recording.raw), rawChecksum(b.recording.raw));
    EXPECT_NE(a.recording.raw, c.recording.raw);
}

TEST_F(KnownScene, NoiseHasTheConfiguredSpread) {
    SensorParams p = sensor;
    p.noise_sigma_mm = 0.05;
    p.z_scale_mm = 0.001;
    const RenderResult out = render(scene, library, p, 3);
    ASSERT_TRUE(out.ok);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int r = 0; r < out.recording.rows; ++r) {
        for (int c = 0; c < out.recording.cols; ++c) {
            if (out.truth.label(r, c) != 0) continue;  // the box top, z = 12
            const double e = rawToZ(out.recording, r, c) - 12.0;
            if (std::isnan(e)) continue;
            sum += e;
            sum2 += e * e;
            ++n;
        }
    }
    ASSERT_GT(n, 20000);
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.002);
    EXPECT_NEAR(sd, 0.05, 0.002);
}

TEST_F(KnownScene, MixedPointsAppearOnlyAtStepsAndOutliersAreLabelled) {
    SensorParams p = sensor;
    p.mixed_probability = 1.0;
    p.outlier_probability = 1e-3;
    const RenderResult out = render(scene, library, p, 5);
    ASSERT_TRUE(out.ok);
    int between = 0, outliers = 0;
    for (int r = 0; r < out.recording.rows; ++r) {
        for (int c = 0; c < out.recording.cols; ++c) {
            const int label = out.truth.label(r, c);
            outliers += label == kLabelOutlier;
            if (label != 0) continue;
            const double z = rawToZ(out.recording, r, c);
            if (z > 1.0 && z < 11.0) ++between;  // on the box, between plate and top
        }
    }
    EXPECT_GT(between, 300);   // the box's outline is ~ 2 (200 + 125) cells, minus shadowed sides
    EXPECT_GT(outliers, 150);  // 1e-3 of 250 000 cells = 250 expected
    EXPECT_LT(outliers, 350);
}

TEST(Stage, RampRippleEncoderAndOriginOffset) {
    SensorParams p = testing::smallSensor();
    p.profiles = 2000;
    p.start_speed_fraction = 0.5;
    p.ramp_time_s = 0.2;  // 400 profiles at 2 kHz
    p.speed_ripple_fraction = 0.0;
    p.y_origin_offset_mm = 3.5;
    const RenderResult out = render(testing::emptyScene(), PartLibrary::standard(), p, 1);
    ASSERT_TRUE(out.ok);
    const auto& rows = out.recording.row_info;
    EXPECT_NEAR(rows[1].y_mm - rows[0].y_mm, 0.5 * 0.2, 1e-3);  // half speed at the start
    EXPECT_NEAR(rows[1999].y_mm - rows[1998].y_mm, 0.2, 1e-9);  // nominal after the ramp
    EXPECT_NEAR(rows[0].y_mm, 3.5, 1e-12);
    for (std::size_t k = 1; k < rows.size(); ++k) {
        ASSERT_GT(rows[k].y_mm, rows[k - 1].y_mm);
        ASSERT_DOUBLE_EQ(rows[k].timestamp_s, k / 2000.0);
        ASSERT_EQ(rows[k].encoder, std::llround((rows[k].y_mm - 3.5) / 0.005));
    }
    EXPECT_EQ(out.recording.camera.model, "SimRanger");
    EXPECT_EQ(out.recording.scan.profiles_per_block, 512);
}

TEST(Render, RejectsUnknownPartsAndBadParams) {
    Scene s = testing::emptyScene();
    s.parts.push_back({"no_such_part", Eigen::Isometry3d::Identity()});
    const RenderResult a = render(s, PartLibrary::standard(), testing::smallSensor(), 1);
    EXPECT_FALSE(a.ok);
    EXPECT_NE(a.message.find("no_such_part"), std::string::npos);
    SensorParams p = testing::smallSensor();
    p.triangulation_angle_deg = 0.0;
    const RenderResult b = render(testing::emptyScene(), PartLibrary::standard(), p, 1);
    EXPECT_FALSE(b.ok);
    EXPECT_NE(b.message.find("triangulation_angle_deg"), std::string::npos);
}

}  // namespace
}  // namespace pickcell::sim
