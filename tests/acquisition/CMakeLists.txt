# Camera tests: each process enters its own loopback-only network namespace (netns_main).
foreach(t profile_camera_test camera_failure_test)
    pickcell_add_test(${t}.cpp pickcell_acquisition pickcell_simcam pickcell_core)
    target_sources(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
endforeach()
pickcell_add_test(block_info_test.cpp pickcell_acquisition pickcell_calibration pickcell_core)
pickcell_add_test(sensor_to_world_test.cpp pickcell_calibration pickcell_core)
target_compile_definitions(camera_failure_test PRIVATE
    SIMCAM_SERVE_HELPER="$<TARGET_FILE:simcam_serve_helper>")

# Camera loss without a leak, checked once per test run under valgrind (not discovered as a
# plain gtest: it only means something under valgrind). Only "definitely lost" blocks fail
# it: GLib's type system and Aravis' per-process caches stay "still reachable" or "possibly
# lost" by design and are not ours; valgrind.supp holds what else is known noise.
add_executable(camera_loss_leak_test camera_loss_leak_test.cpp ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
target_link_libraries(camera_loss_leak_test PRIVATE pickcell_acquisition pickcell_simcam pickcell_core
    GTest::gtest)
find_program(PICKCELL_VALGRIND valgrind)
if(PICKCELL_VALGRIND)
    add_test(NAME camera_loss_leak_valgrind COMMAND ${PICKCELL_VALGRIND} --quiet
        --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite
        --suppressions=${CMAKE_CURRENT_SOURCE_DIR}/valgrind.supp --error-exitcode=99
        $<TARGET_FILE:camera_loss_leak_test>)
else()
    add_test(NAME camera_loss_leak_valgrind COMMAND ${CMAKE_COMMAND} -E false)
    message(WARNING "valgrind not found: camera_loss_leak_valgrind will fail (scripts/install-deps)")
endif()
set_tests_properties(camera_loss_leak_valgrind PROPERTIES TIMEOUT 240)

# A simulator-rendered scene served and scanned over GigE Vision, in its own namespace.
pickcell_add_test(known_scene_test.cpp pickcell_acquisition pickcell_simcam pickcell_sim pickcell_core)
target_sources(known_scene_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
