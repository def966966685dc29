pickcell_add_test(template_db_test.cpp pickcell_templates)
# template check runs the cell's matcher (app/cell) and the pickcell command.
pickcell_add_test(template_check_test.cpp pickcell_cell)
add_dependencies(template_check_test pickcell)
# from-mesh templates of the V2D63x model against simulated scenes of it, as processes.
pickcell_add_test(from_mesh_match_test.cpp pickcell_templates)
target_link_libraries(from_mesh_match_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(from_mesh_match_test pickcell)
