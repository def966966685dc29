# Benchmarks (built with -DPICKCELL_BENCH=ON; `make bench` runs them all).
find_package(benchmark REQUIRED)
# bench/common/bench_json.h: the --json output every benchmark shares.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
file(GLOB bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${bench_dirs})
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
