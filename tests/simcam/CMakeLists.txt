# Camera tests: each process enters its own loopback-only network namespace (netns_main).
foreach(t sim_camera_server_test arv_tool_test)
    pickcell_add_test(${t}.cpp pickcell_simcam pickcell_acquisition pickcell_core PkgConfig::ARAVIS)
    target_sources(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
endforeach()
# A served camera as its own process (READY line, SIGTERM), for the process-level tests.
add_executable(simcam_serve_helper simcam_serve_helper.cpp)
target_link_libraries(simcam_serve_helper PRIVATE pickcell_simcam pickcell_core)
target_compile_definitions(arv_tool_test PRIVATE
    SIMCAM_SERVE_HELPER="$<TARGET_FILE:simcam_serve_helper>")
