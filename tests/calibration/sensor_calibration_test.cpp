// The step-gauge fit recovers a known mis-calibration from a noisy scan and
// refuses scans it cannot calibrate from.
#include "calibration/sensor_calibration.h"

#include <gtest/gtest.h>

#include "gauge_scan.h"

namespace pickcell {
namespace {

using testing::GaugeScene;

constexpr double kDeg = M_PI / 180.0;

// RMS and largest per-column mean of z_cal - true height over the cells off
// the step edges (two columns either side) and not outliers.
struct MapError {
    double rms = 0.0, worst_column_mean = 0.0;
};
MapError mapError(const RangeMap& map, const GaugeScene& g, double outlier_mm = 1.0) {
    double sum2 = 0.0;
    int n = 0;
    std::vector<double> col_sum(static_cast<std::size_t>(map.cols()), 0.0);
    std::vector<int> col_n(static_cast<std::size_t>(map.cols()), 0);
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const Point3f& p = map.at(r, c);
            const double h = g.height(p.x, p.y);
            if (g.height(p.x - 2 * g.x_spacing_mm, p.y) != h ||
                g.height(p.x + 2 * g.x_spacing_mm, p.y) != h ||
                g.height(p.x, p.y - 2 * g.y_spacing_mm) != h ||
                g.height(p.x, p.y + 2 * g.y_spacing_mm) != h)
                continue;
            const double e = p.z - h;
            if (std::abs(e) > outlier_mm) continue;  // an outlier of the simulated camera
            sum2 += e * e;
            ++n;
            col_sum[static_cast<std::size_t>(c)] += e;
            ++col_n[static_cast<std::size_t>(c)];
        }
    }
    MapError out;
    out.rms = std::sqrt(sum2 / n);
    for (std::size_t c = 0; c < col_sum.size(); ++c) {
        if (col_n[c] > 0)
            out.worst_column_mean =
                std::max(out.worst_column_mean, std::abs(col_sum[c] / col_n[c]));
    }
    return out;
}

class SensorCalibrationTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(SensorCalibrationTest, RecoversScaleOffsetAndTilt) {
    GaugeScene g;
    g.truth = testing::misCalibration();
    const RangeMap scan = toRangeMap(testing::gaugeRecording(g, GetParam()));
    SensorCalibrationParams params;
    params.column_table = false;
    const SensorCalibrationResult fit = fitSensorCalibration(scan, g.gauge, params);
    ASSERT_TRUE(fit.ok) << fit.message;
    const SensorCalibration& c = fit.calibration;
    EXPECT_NEAR(c.range_scale, g.truth.range_scale, 5e-4);
    EXPECT_NEAR(c.range_offset_mm, g.truth.range_offset_mm, 0.01);
    EXPECT_NEAR(c.tilt_x_rad / kDeg, g.truth.tilt_x_rad / kDeg, 0.002);
    EXPECT_NEAR(c.tilt_y_rad / kDeg, g.truth.tilt_y_rad / kDeg, 0.002);
    // Residual of the fit: the camera's noise (0.02 mm) and quantisation, no model error.
    EXPECT_LT(fit.rms_mm, 0.03) << fit.message;
    ASSERT_EQ(fit.cells_per_level.size(), 5u);

    const CalibratedMap cal = calibrateMap(scan, c);
    ASSERT_TRUE(cal.ok) << cal.message;
    const MapError e = mapError(cal.map, g);
    EXPECT_LT(e.rms, 0.03);
    EXPECT_LT(e.worst_column_mean, 0.02);
    // Without the correction the same map is millimetres off.
    EXPECT_GT(mapError(scan, g, 100.0).rms, 1.0);

    // With the table on and no bow, the table stays at the noise and s is unchanged.
    const SensorCalibrationResult with_table = fitSensorCalibration(scan, g.gauge, {});
    ASSERT_TRUE(with_table.ok) << with_table.message;
    EXPECT_NEAR(with_table.calibration.range_scale, g.truth.range_scale, 5e-4);
    for (double k : with_table.calibration.column_correction_mm) EXPECT_LT(std::abs(k), 0.02);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SensorCalibrationTest, ::testing::Values(1u, 2u, 3u));

TEST(SensorCalibration, ColumnTableTakesOutABowedLaserLine) {
    GaugeScene g;
    g.truth = testing::misCalibration();
    g.truth.column_correction_mm.resize(static_cast<std::size_t>(g.cols));
    for (int c = 0; c < g.cols; ++c) {  // a bow of +-0.15 mm along the laser line
        const double u = 2.0 * c / (g.cols - 1) - 1.0;
        g.truth.column_correction_mm[static_cast<std::size_t>(c)] = 0.15 * (1.0 - 2.0 * u * u);
    }
    const RangeMap scan = toRangeMap(testing::gaugeRecording(g, 11));

    SensorCalibrationParams without;
    without.column_table = false;
    const SensorCalibrationResult plain = fitSensorCalibration(scan, g.gauge, without);
    ASSERT_TRUE(plain.ok) << plain.message;
    const SensorCalibrationResult table = fitSensorCalibration(scan, g.gauge, {});
    ASSERT_TRUE(table.ok) << table.message;
    ASSERT_EQ(table.calibration.column_correction_mm.size(), static_cast<std::size_t>(g.cols));
    EXPECT_NEAR(table.calibration.range_scale, g.truth.range_scale, 1e-3);
    EXPECT_NEAR(table.calibration.tilt_y_rad / kDeg, g.truth.tilt_y_rad / kDeg, 0.003);

    const MapError e_plain = mapError(calibrateMap(scan, plain.calibration).map, g);
    const MapError e_table = mapError(calibrateMap(scan, table.calibration).map, g);
    EXPECT_GT(e_plain.worst_column_mean, 0.08);  // the bow is left in
    EXPECT_LT(e_table.worst_column_mean, 0.02);  // the table takes it out
    EXPECT_LT(e_table.rms, 0.03);
}

TEST(SensorCalibration, RefusesDegenerateScans) {
    GaugeScene g;
    g.truth = testing::misCalibration();
    const SensorCalibrationParams params;

    GaugeScene flat = g;
    flat.gauge_x_mm = 1e4;  // the gauge is not in the scan
    const SensorCalibrationResult f =
        fitSensorCalibration(toRangeMap(testing::gaugeRecording(flat, 1)), g.gauge, params);
    EXPECT_FALSE(f.ok);
    EXPECT_NE(f.message.find("flat"), std::string::npos) << f.message;

    const RangeMap scan = toRangeMap(testing::gaugeRecording(g, 1));
    StepGauge one;
    one.steps = {{5.0, 30.0}};
    const SensorCalibrationResult s = fitSensorCalibration(scan, one, params);
    EXPECT_FALSE(s.ok);
    EXPECT_NE(s.message.find("at least 2"), std::string::npos) << s.message;

    StepGauge wrong = g.gauge;  // gauge.yaml of another gauge: a 40 mm step nobody sees
    wrong.steps.push_back({40.0, 30.0});
    const SensorCalibrationResult w = fitSensorCalibration(scan, wrong, params);
    EXPECT_FALSE(w.ok);
    EXPECT_NE(w.message.find("gauge level 40 mm"), std::string::npos) << w.message;

    const SensorCalibrationResult n = fitSensorCalibration(RangeMap(50, 50), g.gauge, params);
    EXPECT_FALSE(n.ok);
    EXPECT_NE(n.message.find("no valid cells"), std::string::npos) << n.message;
    EXPECT_FALSE(fitSensorCalibration(RangeMap(), g.gauge, params).ok);

    StepGauge same = g.gauge;
    same.steps[1].height_mm = same.steps[0].height_mm;
    EXPECT_NE(fitSensorCalibration(scan, same, params).message.find("same height"),
              std::string::npos);
}

TEST(SensorCalibration, TableOfAnotherWidthIsRefused) {
    SensorCalibration c;
    c.column_correction_mm.assign(10, 0.0);
    const CalibratedMap m = calibrateMap(RangeMap(4, 12), c);
    EXPECT_FALSE(m.ok);
    EXPECT_NE(m.message.find("10 columns, the scan has 12"), std::string::npos) << m.message;
}

}  // namespace
}  // namespace pickcell
