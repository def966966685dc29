add_library(pickcell_config cell_config.cpp)
target_link_libraries(pickcell_config
    PUBLIC pickcell_acquisition pickcell_segmentation pickcell_matching pickcell_core
    PRIVATE yaml-cpp)

# One file per subcommand in commands/; main.cpp lists them.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(pickcell main.cpp ${command_sources})
target_link_libraries(pickcell PRIVATE
    pickcell_config pickcell_matching pickcell_templates pickcell_segmentation
    pickcell_acquisition pickcell_sim pickcell_simcam pickcell_calibration pickcell_core
    spdlog::spdlog CLI11::CLI11)

# The cell server's protocol and sockets (no pipeline dependency: testable alone).
find_package(SQLite3 REQUIRED)
add_library(pickcell_server server/protocol.cpp server/cell_server.cpp server/cycle_history.cpp)
target_link_libraries(pickcell_server PUBLIC pickcell_core Eigen3::Eigen Threads::Threads
    PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3)
target_link_libraries(pickcell PRIVATE pickcell_server)

# The pick cycle shared by cycle, serve, replay, demo and eval.
add_library(pickcell_cell cell/pick_cycle.cpp cell/overlay.cpp cell/part_templates.cpp
    cell/truth_check.cpp cell/cell_session.cpp cell/sim_bin.cpp cell/evaluation.cpp
    cell/cell_calibration.cpp cell/template_check.cpp)
target_link_libraries(pickcell_cell PUBLIC pickcell_config pickcell_server pickcell_matching
    pickcell_segmentation pickcell_templates pickcell_acquisition pickcell_simcam pickcell_sim
    pickcell_calibration pickcell_core nlohmann_json::nlohmann_json
    PRIVATE spdlog::spdlog)
target_link_libraries(pickcell PRIVATE pickcell_cell)
