# pickcell_simcam: a simulated profile camera served as a GigE Vision device (Aravis).
add_library(pickcell_simcam genicam_xml.cpp sim_camera_server.cpp serve.cpp)
target_link_libraries(pickcell_simcam PUBLIC pickcell_acquisition pickcell_core
    PRIVATE PkgConfig::ARAVIS Threads::Threads)
