# pickcell_calibration: sensor -> world maths (Scan3d linear axes, stage model for y), the
# step-gauge sensor fit, the robot fit and calibration.yaml.
add_library(pickcell_calibration sensor_to_world.cpp stage_model.cpp sensor_calibration.cpp
    robot_calibration.cpp calibration_file.cpp)
target_link_libraries(pickcell_calibration PUBLIC pickcell_core Ceres::ceres Eigen3::Eigen
    PRIVATE yaml-cpp)
