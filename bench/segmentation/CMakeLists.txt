add_executable(segmentation_bench segmentation_bench.cpp)
target_link_libraries(segmentation_bench PRIVATE pickcell_segmentation pickcell_pcl
    nlohmann_json::nlohmann_json)
