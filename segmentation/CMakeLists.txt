add_library(pickcell_segmentation
    clustering.cpp convexity.cpp grid_bounds.cpp plate.cpp plate_io.cpp restoration.cpp segment.cpp
    selection.cpp statistical_filter.cpp)
target_link_libraries(pickcell_segmentation PUBLIC pickcell_core PRIVATE yaml-cpp TBB::tbb)
# The filter's square roots are of squared distances (never negative): without
# errno handling they compile to one instruction and vectorise. Its 8-lane
# helpers (lanes.h) are always inlined into the one AVX2-compiled function, so
# no 32-byte vector crosses a call: GCC's note on that ABI (-Wpsabi) is moot.
set_source_files_properties(statistical_filter.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-math-errno;-Wno-psabi")
