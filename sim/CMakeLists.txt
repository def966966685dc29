# pickcell_sim: header-only until the simulator issue lands.
add_library(pickcell_sim INTERFACE)
target_link_libraries(pickcell_sim INTERFACE pickcell_core)
