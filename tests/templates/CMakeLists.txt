pickcell_add_test(template_db_test.cpp pickcell_templates)
# template check runs the cell's matcher (app/cell) and the pickcell command.
pickcell_add_test(template_check_test.cpp pickcell_cell)
add_dependencies(template_check_test pickcell)
