pickcell_add_test(cell_config_test.cpp pickcell_config)
pickcell_add_test(cli_test.cpp pickcell_core)
add_dependencies(cli_test pickcell)
pickcell_add_test(cell_server_test.cpp pickcell_server)
target_link_libraries(cell_server_test PRIVATE nlohmann_json::nlohmann_json)
pickcell_add_test(cycle_history_test.cpp pickcell_server)
# Runs `pickcell demo` (GigE Vision on loopback) inside its own network namespace.
pickcell_add_test(demo_test.cpp pickcell_core)
target_sources(demo_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
target_link_libraries(demo_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(demo_test pickcell)
# `pickcell sim serve` as a process with arv-tool-0.8 and `pickcell scan` as clients.
pickcell_add_test(sim_serve_test.cpp pickcell_core)
target_sources(sim_serve_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
add_dependencies(sim_serve_test pickcell)
# calibrate sensor|robot and a cycle through calibration.yaml, as processes.
pickcell_add_test(calibrate_cli_test.cpp pickcell_calibration)
target_link_libraries(calibrate_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(calibrate_cli_test pickcell)
