# A test that runs the pickcell executable as a process; with NETNS its whole
# process runs in a network namespace of its own (tests/netns_main.cpp), for
# GigE Vision cameras and servers on loopback.
function(pickcell_add_cli_test file)
    cmake_parse_arguments(arg "NETNS" "" "" ${ARGN})
    get_filename_component(name ${file} NAME_WE)
    pickcell_add_test(${file} ${arg_UNPARSED_ARGUMENTS} nlohmann_json::nlohmann_json)
    if(arg_NETNS)
        target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/netns_main.cpp)
    endif()
    add_dependencies(${name} pickcell)
endfunction()

pickcell_add_test(cell_config_test.cpp pickcell_config)
pickcell_add_test(cell_server_test.cpp pickcell_server nlohmann_json::nlohmann_json)
pickcell_add_test(cycle_history_test.cpp pickcell_server)
pickcell_add_cli_test(cli_test.cpp pickcell_core)
# `pickcell demo` (GigE Vision on loopback).
pickcell_add_cli_test(demo_test.cpp pickcell_core NETNS)
pickcell_add_test(evaluation_test.cpp pickcell_cell)
# Templates of simulated parts: faces up to symmetry, yaw variants.
pickcell_add_test(part_templates_test.cpp pickcell_cell)
# `pickcell eval --scenes 3`: the harness end to end on simulated scenes.
pickcell_add_cli_test(eval_test.cpp pickcell_core)
# `pickcell sim serve` as a process with arv-tool-0.8 and `pickcell scan` as clients.
pickcell_add_cli_test(sim_serve_test.cpp pickcell_core NETNS)
# `pickcell serve --simulate`: a robot empties the simulated bin, every pick
# checked against the ground truth.
pickcell_add_cli_test(serve_sim_bin_test.cpp pickcell_cell NETNS)
# `pickcell serve --camera` with a `pickcell sim serve` camera killed mid-cycle.
pickcell_add_cli_test(serve_camera_loss_test.cpp pickcell_core NETNS)
# `pickcell replay`: byte-identical runs, a corrupt input in the batch.
pickcell_add_cli_test(replay_test.cpp pickcell_core)
# calibrate sensor|robot and a cycle through calibration.yaml, as processes.
pickcell_add_cli_test(calibrate_cli_test.cpp pickcell_calibration)
