#include "segmentation/plate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "core/error.h"

namespace pickcell {
namespace {

// Empty plate tilted by (0.02, -0.01) mm/mm at 10 mm, Gaussian noise 0.05 mm, with
// 20 % outliers (dust, reflections) up to 8 mm above it and a few missing cells.
RangeMap tiltedPlate(uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    RangeMap map(120, 150);
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const float x = c * 0.2f, y = r * 0.15f, roll = u(rng);
            if (roll < 0.05f) continue;
            float z = 10.0f + 0.02f * x - 0.01f * y + noise(rng);
            if (roll > 0.8f) z += 8.0f * u(rng);
            map.at(r, c) = {x, y, z};
        }
    }
    return map;
}

TEST(Plate, PlaneFitIgnoresOutliersAndTilt) {
    const RangeMap map = tiltedPlate(3);
    PlateParams p;
    p.inlier_mm = 0.2;
    const PlateFit fit = fitPlate(map, p);
    ASSERT_TRUE(fit.ok) << fit.message;
    // n ∝ (-0.02, 0.01, 1): compare slopes and height at the origin.
    const double* n = fit.model.normal;
    EXPECT_NEAR(-n[0] / n[2], 0.02, 5e-4);
    EXPECT_NEAR(-n[1] / n[2], -0.01, 5e-4);
    EXPECT_NEAR(fit.model.offset_mm / n[2], 10.0, 0.01);
    EXPECT_NEAR(fit.model.rms_mm, 0.05, 0.01);
    EXPECT_NEAR(std::hypot(n[0], n[1], n[2]), 1.0, 1e-12);
    // Deterministic for a seed.
    const PlateFit again = fitPlate(map, p);
    EXPECT_EQ(again.model.offset_mm, fit.model.offset_mm);
}

TEST(Plate, SubtractionSeparatesObjectsOnTiltedPlate) {
    RangeMap scan = tiltedPlate(4);
    PlateParams p;
    const PlateFit fit = fitPlate(tiltedPlate(5), p);
    ASSERT_TRUE(fit.ok);
    // Clean the outliers of the scan and put a 1 mm high part at rows 40..59, cols 40..79.
    for (int r = 0; r < scan.rows(); ++r) {
        for (int c = 0; c < scan.cols(); ++c) {
            Point3f& q = scan.at(r, c);
            if (!q.valid()) continue;
            q.z = 10.0f + 0.02f * q.x - 0.01f * q.y;
            if (r >= 40 && r < 60 && c >= 40 && c < 80) q.z += 1.0f;
        }
    }
    const PlateSubtraction s = subtractPlate(scan, fit.model, p);
    ASSERT_TRUE(s.ok);
    for (CellIndex i : s.object_cells) {
        EXPECT_TRUE(scan.rowOf(i) >= 40 && scan.rowOf(i) < 60 && scan.colOf(i) >= 40 &&
                    scan.colOf(i) < 80);
    }
    EXPECT_GT(s.object_cells.size(), 20u * 40 * 9 / 10);
    EXPECT_EQ(s.plate_cells + static_cast<int>(s.object_cells.size()),
              static_cast<int>(countValid(scan)));

    // The paper's z_max: on a tilted plate, z_max (the high corner plus outliers)
    // swallows the 1 mm part.
    PlateParams zmax;
    zmax.method = "zmax";
    const PlateFit zfit = fitPlate(tiltedPlate(5), zmax);
    ASSERT_TRUE(zfit.ok);
    EXPECT_GT(zfit.model.z_max_mm, 15.0);
    EXPECT_TRUE(subtractPlate(scan, zfit.model, zmax).object_cells.empty());
}

TEST(Plate, FitFailsWithoutAPlate) {
    RangeMap few(3, 3);
    few.at(0, 0) = {0, 0, 1};
    EXPECT_FALSE(fitPlate(few, PlateParams{}).ok);
    // Uniform random heights: no plane gathers half of the cells.
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 20.0f);
    RangeMap chaos(50, 50);
    for (int r = 0; r < 50; ++r) {
        for (int c = 0; c < 50; ++c) chaos.at(r, c) = {c * 0.2f, r * 0.2f, u(rng)};
    }
    const PlateFit fit = fitPlate(chaos, PlateParams{});
    EXPECT_FALSE(fit.ok);
    EXPECT_NE(fit.message.find("inliers"), std::string::npos);
}

class PlateFileTest : public ::testing::Test {
  protected:
    void TearDown() override { std::remove(path.c_str()); }
    void write(const std::string& text) { std::ofstream(path) << text; }
    std::string path = ::testing::TempDir() + "plate_model_test.yaml";
};

TEST_F(PlateFileTest, RoundTripIsExact) {
    const PlateFit fit = fitPlate(tiltedPlate(6), PlateParams{});
    ASSERT_TRUE(fit.ok);
    savePlateModel(fit.model, path);
    const PlateModel m = loadPlateModel(path);
    EXPECT_EQ(m.method, fit.model.method);
    EXPECT_EQ(m.z_max_mm, fit.model.z_max_mm);
    EXPECT_EQ(m.offset_mm, fit.model.offset_mm);
    EXPECT_EQ(m.rms_mm, fit.model.rms_mm);
    EXPECT_EQ(m.inliers, fit.model.inliers);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.normal[k], fit.model.normal[k]);
}

TEST_F(PlateFileTest, BadFilesThrowFileErrorNamingTheProblem) {
    auto expectError = [&](const std::string& text, const std::string& needle) {
        write(text);
        try {
            loadPlateModel(path);
            ADD_FAILURE() << "no error for: " << text;
        } catch (const FileError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
            EXPECT_EQ(e.path(), path);
        }
    };
    const std::string good =
        "format: pickcell-plate-1\nmethod: plane\nz_max_mm: 3\nnormal: [0, 0, 1]\n"
        "offset_mm: 2\nrms_mm: 0.1\ninliers: 10\nvalid_cells: 12\n";
    write(good);
    EXPECT_EQ(loadPlateModel(path).offset_mm, 2.0);
    expectError("format: [unclosed\n", "not valid YAML");
    expectError("- a\n- b\n", "mapping");
    expectError("format: other\n", "format");
    expectError(good.substr(0, good.find("offset_mm")), "offset_mm");
    std::string bad_number = good;
    bad_number.replace(bad_number.find("rms_mm: 0.1"), 11, "rms_mm: abc");
    expectError(bad_number, "rms_mm");
    std::string down = good;
    down.replace(down.find("[0, 0, 1]"), 9, "[0, 0, -1]");
    expectError(down, "normal");
    std::string method = good;
    method.replace(method.find("plane"), 5, "cone");
    expectError(method, "method");
    EXPECT_THROW(loadPlateModel(path + ".missing"), FileError);
}

}  // namespace
}  // namespace pickcell
