add_library(pickcell_templates template.cpp)
target_link_libraries(pickcell_templates PUBLIC pickcell_core Eigen3::Eigen)
