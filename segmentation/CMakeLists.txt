add_library(pickcell_segmentation
    clustering.cpp convexity.cpp grid_bounds.cpp plate.cpp plate_io.cpp restoration.cpp segment.cpp
    selection.cpp statistical_filter.cpp)
target_link_libraries(pickcell_segmentation PUBLIC pickcell_core PRIVATE yaml-cpp TBB::tbb)
