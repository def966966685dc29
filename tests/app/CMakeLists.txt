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
# `pickcell serve --simulate` as a process: a robot empties the simulated bin,
# every pick checked against the ground truth (own network namespace).
pickcell_add_test(serve_sim_bin_test.cpp pickcell_cell)
target_sources(serve_sim_bin_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
target_link_libraries(serve_sim_bin_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(serve_sim_bin_test pickcell)
# `pickcell serve --camera` with a `pickcell sim serve` camera killed mid-cycle.
pickcell_add_test(serve_camera_loss_test.cpp pickcell_core)
target_sources(serve_camera_loss_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
target_link_libraries(serve_camera_loss_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(serve_camera_loss_test pickcell)
# `pickcell replay`: byte-identical runs, a corrupt input in the batch.
pickcell_add_test(replay_test.cpp pickcell_core)
add_dependencies(replay_test pickcell)
