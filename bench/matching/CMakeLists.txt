# Matching benchmark: one alignment against PCL's ICP with normals, and the
# paper's 13 clusters x 8 templates. Uses the test-only part renderer.
find_package(PCL 1.13 REQUIRED COMPONENTS registration)
add_executable(bench_matching bench_matching.cpp)
target_include_directories(bench_matching PRIVATE ${PROJECT_SOURCE_DIR}/tests/matching)
target_link_libraries(bench_matching PRIVATE pickcell_matching pickcell_pcl ${PCL_REGISTRATION_LIBRARIES}
    nlohmann_json::nlohmann_json)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads when PCL's
# registration templates (Umeyama, point-to-plane LLS) are inlined here.
target_compile_options(bench_matching PRIVATE -Wno-array-bounds)

# Recognition from no start against OpenCV's PPF3DDetector (opencv_contrib
# surface_matching, Debian libopencv-contrib-dev).
find_package(OpenCV REQUIRED COMPONENTS core surface_matching)
add_executable(recognition_bench recognition_bench.cpp)
target_include_directories(recognition_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/matching)
target_link_libraries(recognition_bench PRIVATE pickcell_matching nlohmann_json::nlohmann_json
    ${OpenCV_LIBS})

# Recognition in clutter: pickcell's pick cycle against the same PPF3DDetector on
# whole simulated piles (the scenes of `pickcell eval`), judged against their truth.
add_executable(clutter_recognition_bench clutter_recognition_bench.cpp)
target_link_libraries(clutter_recognition_bench PRIVATE pickcell_cell nlohmann_json::nlohmann_json
    ${OpenCV_LIBS})
