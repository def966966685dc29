add_library(pickcell_config cell_config.cpp)
target_link_libraries(pickcell_config
    PUBLIC pickcell_acquisition pickcell_segmentation pickcell_matching pickcell_core
    PRIVATE yaml-cpp)

add_executable(pickcell main.cpp
    commands/config_command.cpp commands/demo_command.cpp commands/export_command.cpp
    commands/pending.cpp)
target_link_libraries(pickcell PRIVATE pickcell_config spdlog::spdlog CLI11::CLI11)
