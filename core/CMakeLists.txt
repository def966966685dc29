add_library(pickcell_core
    atomic_file.cpp base64.cpp checksum.cpp clock.cpp cloud_io.cpp import.cpp range_map.cpp recording.cpp)
target_include_directories(pickcell_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(pickcell_core
    PUBLIC Eigen3::Eigen pickcell_pcl ${OpenCV_LIBS}
    PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
target_include_directories(pickcell_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
