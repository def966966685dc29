# pickcell_calibration: header-only until its module issue lands.
add_library(pickcell_calibration INTERFACE)
target_link_libraries(pickcell_calibration INTERFACE pickcell_core)
