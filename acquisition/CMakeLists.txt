# pickcell_acquisition: GigE Vision profile camera -> calibrated recordings (Aravis).
add_library(pickcell_acquisition block_info.cpp profile_camera.cpp camera_reaper.cpp)
target_link_libraries(pickcell_acquisition PUBLIC pickcell_calibration pickcell_core
    PRIVATE PkgConfig::ARAVIS Threads::Threads)
