# pickcell_templates: header-only until its module issue lands.
add_library(pickcell_templates INTERFACE)
target_link_libraries(pickcell_templates INTERFACE pickcell_core)
