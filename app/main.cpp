// pickcell: the bin-picking cell application. Thin: parses the command line,
// sets up logging and hands over to one subcommand (app/commands/).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands/command.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
    using namespace pickcell;
    CLI::App app{"pickcell: bin picking of free-form parts from laser-triangulation range maps"};
    app.set_version_flag("--version", std::string("pickcell ") + kVersion);
    app.require_subcommand(1);
    int verbosity = 0;
    bool quiet = false;
    app.add_flag("-v,--verbose", verbosity, "More log output (-vv for trace)");
    app.add_flag("-q,--quiet", quiet, "Only errors");

    std::vector<Command> commands = {
        addDemoCommand(app),
        addSimCommand(app),
        addScanCommand(app),
        addCycleCommand(app),
        addServeCommand(app),
        addReplayCommand(app),
        addTemplateCommand(app),
        addCalibrateCommand(app),
        addEvalCommand(app),
        addHistoryCommand(app),
        addConfigCommand(app),
        addExportCommand(app),
    };

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? kExitOk : kExitUsage;
    }

    auto logger = spdlog::stderr_color_mt("pickcell");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("%^[%l]%$ %v");
    spdlog::set_level(quiet            ? spdlog::level::err
                      : verbosity >= 2 ? spdlog::level::trace
                      : verbosity == 1 ? spdlog::level::debug
                                       : spdlog::level::info);

    for (const Command& cmd : commands) {
        if (!cmd.parser->parsed()) continue;
        try {
            return cmd.run();
        } catch (const ConfigError& e) {
            spdlog::error("configuration: {}", e.what());
            return kExitUsage;
        } catch (const Error& e) {
            spdlog::error("{}", e.what());
            return kExitFailure;
        } catch (const std::exception& e) {
            spdlog::error("unexpected failure: {}", e.what());
            return kExitFailure;
        }
    }
    return kExitUsage;
}
