# Camera tests: each process enters its own loopback-only network namespace (netns_main).
foreach(t profile_camera_test camera_failure_test)
    pickcell_add_test(${t}.cpp pickcell_acquisition pickcell_simcam pickcell_core)
    target_sources(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
endforeach()
pickcell_add_test(block_info_test.cpp pickcell_acquisition pickcell_calibration pickcell_core)
pickcell_add_test(sensor_to_world_test.cpp pickcell_calibration pickcell_core)
target_compile_definitions(camera_failure_test PRIVATE
    SIMCAM_SERVE_HELPER="$<TARGET_FILE:simcam_serve_helper>")
