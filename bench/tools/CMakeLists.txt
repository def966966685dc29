# Not a benchmark (no "bench" in its name, so run-benchmarks does not run it):
# merges the executables' --json fragments into bench/results/latest.json.
add_executable(merge_results merge_results.cpp)
target_link_libraries(merge_results PRIVATE nlohmann_json::nlohmann_json)
