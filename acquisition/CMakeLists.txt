# pickcell_acquisition: header-only until its module issue lands.
add_library(pickcell_acquisition INTERFACE)
target_link_libraries(pickcell_acquisition INTERFACE pickcell_core)
