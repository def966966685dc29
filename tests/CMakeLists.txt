# One gtest executable per test file (conventions §10).
# Real third-party scans live beside the checkout, in ../shared/data.
set(PICKCELL_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data")

function(pickcell_add_test file)
    get_filename_component(name ${file} NAME_WE)
    add_executable(${name} ${file})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
        PICKCELL_SHARED_DATA="${PICKCELL_SHARED_DATA}"
        PICKCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        PICKCELL_BINARY="$<TARGET_FILE:pickcell>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(module core calibration sim simcam acquisition segmentation templates matching app)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
        add_subdirectory(${module})
    endif()
endforeach()
