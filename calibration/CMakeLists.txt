# pickcell_calibration: sensor -> world maths (Scan3d linear axes, stage model for y).
add_library(pickcell_calibration sensor_to_world.cpp stage_model.cpp)
target_link_libraries(pickcell_calibration PUBLIC pickcell_core)
