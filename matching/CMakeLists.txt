# pickcell_matching: header-only until its module issue lands.
add_library(pickcell_matching INTERFACE)
target_link_libraries(pickcell_matching INTERFACE pickcell_segmentation pickcell_templates pickcell_core)
