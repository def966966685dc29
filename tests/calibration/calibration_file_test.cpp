// calibration.yaml and pairs.csv: round trips, and every bad key or value is
// refused with its name.
#include "calibration/calibration_file.h"

#include <gtest/gtest.h>

#include <regex>

#include "calibration/robot_calibration.h"
#include "core/error.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

class CalibrationFileTest : public testing::TempDirTest {
  protected:
    static CalibrationFile sample() {
        CalibrationFile f;
        SensorCalibrationRecord s;
        s.calibration.range_scale = 1.0123456789012345;
        s.calibration.range_offset_mm = -3.25;
        s.calibration.tilt_x_rad = 0.01;
        s.calibration.tilt_y_rad = -0.003;
        s.calibration.column_correction_mm = {0.0, 0.125, -0.0625};
        s.gauge = "gauge.yaml";
        s.provenance = {"2026-12-14T05:00:00Z", "scans/gauge", "0.1.0", 0.021, 0.4, 12345};
        f.sensor = s;
        RobotCalibrationRecord r;
        r.T_robot_world.linear() =
            Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
        r.T_robot_world.translation() = Eigen::Vector3d(512.5, -200.25, 31.0);
        r.residuals_mm = {0.05, 0.07, 0.02, 0.04};
        r.provenance = {"2026-12-14T05:10:00Z", "pairs.csv", "0.1.0", 0.05, 0.07, 4};
        f.robot = r;
        return f;
    }
    std::string loadError(const std::string& text) {
        write("c.yaml", text);
        try {
            loadCalibrationFile(path("c.yaml"));
        } catch (const FileError& e) {
            return e.what();
        }
        return "loaded";
    }
};

TEST_F(CalibrationFileTest, RoundTripIsExact) {
    const CalibrationFile f = sample();
    saveCalibrationFile(f, path("calibration.yaml"));
    const CalibrationFile g = loadCalibrationFile(path("calibration.yaml"));
    ASSERT_TRUE(g.sensor && g.robot);
    EXPECT_EQ(g.sensor->calibration.range_scale, f.sensor->calibration.range_scale);
    EXPECT_EQ(g.sensor->calibration.range_offset_mm, f.sensor->calibration.range_offset_mm);
    EXPECT_NEAR(g.sensor->calibration.tilt_x_rad, f.sensor->calibration.tilt_x_rad, 1e-15);
    EXPECT_NEAR(g.sensor->calibration.tilt_y_rad, f.sensor->calibration.tilt_y_rad, 1e-15);
    EXPECT_EQ(g.sensor->calibration.column_correction_mm,
              f.sensor->calibration.column_correction_mm);
    EXPECT_EQ(g.sensor->provenance.samples, 12345);
    EXPECT_EQ(g.sensor->provenance.source, "scans/gauge");
    EXPECT_TRUE(g.robot->T_robot_world.isApprox(f.robot->T_robot_world, 1e-15));
    EXPECT_EQ(g.robot->residuals_mm, f.robot->residuals_mm);
    EXPECT_EQ(g.robot->provenance.created, "2026-12-14T05:10:00Z");

    // Either section alone is a valid file.
    CalibrationFile only_robot = f;
    only_robot.sensor.reset();
    saveCalibrationFile(only_robot, path("robot.yaml"));
    const CalibrationFile h = loadCalibrationFile(path("robot.yaml"));
    EXPECT_FALSE(h.sensor);
    EXPECT_TRUE(h.robot);
    EXPECT_FALSE(loadOrEmptyCalibrationFile(path("none.yaml")).robot);
}

TEST_F(CalibrationFileTest, BadKeysAndValuesAreNamed) {
    saveCalibrationFile(sample(), path("good.yaml"));
    const std::string good = read("good.yaml");
    const auto edit = [&](const std::string& from, const std::string& to) {
        return loadError(std::regex_replace(good, std::regex(from), to));
    };
    EXPECT_NE(edit("range_scale:", "range_sclae:").find("'sensor.range_sclae' is an unknown key"),
              std::string::npos);
    EXPECT_NE(edit("range_scale: [0-9.]+", "range_scale: 7").find("'sensor.range_scale' = '7'"),
              std::string::npos);
    EXPECT_NE(edit("tilt_y_deg: [-0-9.e]+", "tilt_y_deg: abc").find("'sensor.tilt_y_deg'"),
              std::string::npos);
    EXPECT_NE(edit("samples: 4", "samples: -4").find("'robot.samples'"), std::string::npos);
    EXPECT_NE(edit("format: pickcell-calibration-1", "format: other").find("'format'"),
              std::string::npos);
    EXPECT_NE(edit("robot:", "robots:").find("'robots' is an unknown key"), std::string::npos);
    EXPECT_NE(edit("  gauge: .*\n", "").find("'sensor.gauge' is missing"), std::string::npos);
    // A T_robot_world that is not a rigid transform.
    std::string scaled = good;
    const std::size_t at = scaled.find("T_robot_world: [") + 16;
    scaled.insert(at, "2");
    EXPECT_NE(loadError(scaled).find("'robot.T_robot_world'"), std::string::npos);
    EXPECT_NE(edit("T_robot_world: \\[[^,]*,", "T_robot_world: [").find("needs 16 numbers, has 15"),
              std::string::npos);
    EXPECT_NE(loadError("format: [").find("not valid YAML"), std::string::npos);
}

TEST_F(CalibrationFileTest, PairsCsvWithHeaderAndComments) {
    write("pairs.csv",
          "# marks on the plate\nworld_x,world_y,world_z,robot_x,robot_y,robot_z\n"
          "1,2,3,4,5,6\n\n 10.5, 20, 30 ,40,50,60.25  # fourth corner\n");
    const std::vector<PointPair> p = loadPointPairs(path("pairs.csv"));
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p[1].p_world, Eigen::Vector3d(10.5, 20, 30));
    EXPECT_EQ(p[1].p_robot, Eigen::Vector3d(40, 50, 60.25));
    write("bad.csv", "1,2,3,4,5,6\n1,2,3,4,5\n");
    try {
        loadPointPairs(path("bad.csv"));
        FAIL() << "five numbers were accepted";
    } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(loadPointPairs(path("missing.csv")), FileError);
}

TEST(Rigid, RejectsScaleReflectionAndBadLastRow) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    EXPECT_TRUE(isRigid(T));
    std::string why;
    T(0, 0) = -1;
    EXPECT_FALSE(isRigid(T, &why));
    EXPECT_NE(why.find("reflection"), std::string::npos);
    T(0, 0) = 1.01;
    EXPECT_FALSE(isRigid(T, &why));
    EXPECT_NE(why.find("orthonormal"), std::string::npos);
    T(0, 0) = 1;
    T(3, 0) = 1;
    EXPECT_FALSE(isRigid(T, &why));
}

}  // namespace
}  // namespace pickcell
