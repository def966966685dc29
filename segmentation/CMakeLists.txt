# pickcell_segmentation: header-only until its module issue lands.
add_library(pickcell_segmentation INTERFACE)
target_link_libraries(pickcell_segmentation INTERFACE pickcell_core)
