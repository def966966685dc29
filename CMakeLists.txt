cmake_minimum_required(VERSION 3.25)
# C is needed: Debian's VTK (pulled in by PCL's config) looks for MPI::MPI_C.
project(pickcell VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PICKCELL_TESTS "Build the tests" ON)
option(PICKCELL_BENCH "Build the benchmarks" OFF)
option(PICKCELL_WERROR "Treat warnings as errors" ON)

# Warnings as errors for pickcell's own code only (third-party headers are SYSTEM).
add_compile_options(-Wall -Wextra)
if(PICKCELL_WERROR)
    add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io search kdtree segmentation filters)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)  # PkgConfig::BULLET
find_package(embree 3 REQUIRED)                          # target embree, <embree3/rtcore.h>
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

# PCL's CMake config exports plain variables, not a target: wrap them once.
add_library(pickcell_pcl INTERFACE)
target_include_directories(pickcell_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(pickcell_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(pickcell_pcl INTERFACE ${PCL_DEFINITIONS})

configure_file(core/version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)

# Modules, lowest first: dependencies point downward only.
add_subdirectory(core)
add_subdirectory(calibration)
add_subdirectory(sim)
add_subdirectory(simcam)
add_subdirectory(acquisition)
add_subdirectory(segmentation)
add_subdirectory(templates)
add_subdirectory(matching)
add_subdirectory(app)

if(PICKCELL_TESTS)
    enable_testing()
    find_package(GTest 1.12 REQUIRED)
    include(GoogleTest)
    add_subdirectory(tests)
endif()

if(PICKCELL_BENCH)
    add_subdirectory(bench)
endif()
