add_library(pickcell_templates template.cpp template_db.cpp)
target_link_libraries(pickcell_templates PUBLIC pickcell_core Eigen3::Eigen PRIVATE yaml-cpp)
