# One gtest executable per *_test.cpp (part_scenes.h is the shared test-only renderer).
file(GLOB matching_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test ${matching_tests})
    pickcell_add_test(${test} pickcell_matching)
endforeach()
