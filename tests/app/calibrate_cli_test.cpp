// Setting up a cell by the commands (README "Setting up a cell"): the sensor
// calibrated from a simulated step gauge on a tilted plate seen through a
// mis-scaled Scan3d range axis, the robot from point pairs, both merged into
// calibration.yaml, which cell.yaml references, so a cycle's picks come out
// in the robot frame and say which calibration produced them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "calibration/calibration_file.h"
#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Runs pickcell from the source folder, where the gauge scene's mesh path points.
testing::PickcellRun pickcell(const std::string& args) {
    return testing::runCommand(std::string("cd ") + PICKCELL_SOURCE_DIR + " && " + PICKCELL_BINARY +
                               " " + args);
}

class CalibrateCli : public testing::TempDirTest {};

TEST_F(CalibrateCli, SensorAndRobotCalibrationReachThePicks) {
    const std::string data = "tests/calibration/data/";
    ASSERT_EQ(pickcell("sim render --scene " + data + "gauge-scene.yaml --out " + path("gauge"))
                  .exit_code,
              0);
    // The camera's range axis is 1 % off and 0.5 mm shifted: the raw values stay,
    // the Scan3d scale/offset the recording states do not match them.
    const std::string sidecar = read("gauge/recording.yaml");
    const std::regex z_axis("  z: \\{scale: [0-9.e-]+, offset: -10\\}");
    ASSERT_TRUE(std::regex_search(sidecar, z_axis));
    write("gauge/recording.yaml",
          std::regex_replace(sidecar, z_axis, "  z: {scale: 0.0606, offset: -9.5}"));

    const auto sensor = pickcell("calibrate sensor --scan " + path("gauge") + " --gauge " + data +
                                 "gauge.yaml --out " + path("calibration.yaml"));
    ASSERT_EQ(sensor.exit_code, 0) << sensor.output;
    const auto robot =
        pickcell("calibrate robot --pairs " + data + "pairs.csv --out " + path("calibration.yaml"));
    ASSERT_EQ(robot.exit_code, 0) << robot.output;
    const CalibrationFile cal = loadCalibrationFile(path("calibration.yaml"));
    ASSERT_TRUE(cal.sensor && cal.robot) << "robot calibration must merge, not replace";
    // Truth: z = -10 + 0.06 v, read as -9.5 + 0.0606 v, so s = 0.06 / 0.0606; the
    // scene's plate is tilted by Rx(0.3 deg) Ry(-0.4 deg), which the correction undoes.
    const SensorCalibration& s = cal.sensor->calibration;
    EXPECT_NEAR(s.range_scale, 0.06 / 0.0606, 2e-4);
    EXPECT_NEAR(s.tilt_x_rad / kDeg, -0.4, 0.01);
    EXPECT_NEAR(s.tilt_y_rad / kDeg, -0.3, 0.01);
    EXPECT_LT(cal.sensor->provenance.rms_mm, 0.05);
    // pairs.csv: T_robot_world = Trans(450, -120, -20) Rz(90 deg), 0.05 mm noise.
    const Eigen::Isometry3d& T = cal.robot->T_robot_world;
    EXPECT_LT(Eigen::AngleAxisd(T.rotation().transpose() *
                                Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix())
                      .angle() /
                  kDeg,
              0.1);
    EXPECT_LT((T.translation() - Eigen::Vector3d(450, -120, -20)).norm(), 0.3);
    EXPECT_EQ(cal.robot->residuals_mm.size(), 6u);

    // Three pairs are refused and calibration.yaml keeps the good robot section.
    std::ifstream pairs(std::string(PICKCELL_SOURCE_DIR) + "/" + data + "pairs.csv");
    std::string line, three;
    for (int n = 0; n < 5 && std::getline(pairs, line); ++n) three += line + "\n";
    write("three.csv", three);
    const auto few = pickcell("calibrate robot --pairs " + path("three.csv") + " --out " +
                              path("calibration.yaml"));
    EXPECT_EQ(few.exit_code, 1);
    EXPECT_NE(few.output.find("at least 4 point pairs, got 3"), std::string::npos) << few.output;
    EXPECT_TRUE(loadCalibrationFile(path("calibration.yaml")).robot);

    // cell.yaml references calibration.yaml (relative to cell.yaml's folder).
    write("cell.yaml", "calibration:\n  file: calibration.yaml\n");
    const std::string config = " --config " + path("cell.yaml");
    ASSERT_EQ(pickcell("sim render --parts 0 --seed 1 --out " + path("empty")).exit_code, 0);
    ASSERT_EQ(pickcell("calibrate plate --scan " + path("empty") + " --out " + path("plate.yaml") +
                       config)
                  .exit_code,
              0);
    ASSERT_EQ(pickcell("sim render --parts 1 --placement separated --seed 2 --out " + path("one"))
                  .exit_code,
              0);
    const auto add = pickcell("template add --db " + path("db") + " --part thing --from " +
                              path("one") + " --plate " + path("plate.yaml") + config);
    ASSERT_EQ(add.exit_code, 0) << add.output;
    const auto cycle =
        pickcell("cycle --templates " + path("db") + " --plate " + path("plate.yaml") +
                 " --replay " + path("one") + " --out " + path("res") + config);
    ASSERT_EQ(cycle.exit_code, 0) << cycle.output;
    const nlohmann::json result = nlohmann::json::parse(read("res/result.json"));
    EXPECT_NE(result["calibration"].get<std::string>().find("calibration.yaml: sensor"),
              std::string::npos)
        << result["calibration"];
    ASSERT_EQ(result["picks"].size(), 1u);
    const nlohmann::json& pick = result["picks"][0];
    const Eigen::Vector3d world(pick["T_world_part"]["x"], pick["T_world_part"]["y"],
                                pick["T_world_part"]["z"]);
    const Eigen::Vector3d in_robot(pick["T_robot_part"]["x"], pick["T_robot_part"]["y"],
                                   pick["T_robot_part"]["z"]);
    EXPECT_LT((in_robot - T * world).norm(), 1e-3);

    // A direct T_robot_world in cell.yaml beside a robot calibration is a conflict.
    write("both.yaml",
          "calibration:\n  file: calibration.yaml\nrobot:\n  T_robot_world: "
          "[1, 0, 0, 5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n");
    const auto both = pickcell("cycle --templates " + path("db") + " --plate " +
                               path("plate.yaml") + " --replay " + path("one") + " --out " +
                               path("res2") + " --config " + path("both.yaml"));
    EXPECT_EQ(both.exit_code, 2) << both.output;
    EXPECT_NE(both.output.find("keep one of them"), std::string::npos) << both.output;
}

}  // namespace
}  // namespace pickcell
