pickcell_add_test(cell_config_test.cpp pickcell_config)
pickcell_add_test(cli_test.cpp pickcell_core)
add_dependencies(cli_test pickcell)
