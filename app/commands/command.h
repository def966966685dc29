#pragma once
// One pickcell subcommand: its CLI11 parser and what it runs once parsed.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace pickcell {

// Exit codes of pickcell (documented in README.md).
enum ExitCode : int {
    kExitOk = 0,
    kExitFailure = 1,   // the command ran and failed (I/O, camera, no result)
    kExitUsage = 2,     // bad command line or configuration
};

struct Command {
    CLI::App* parser = nullptr;
    std::function<int()> run;
};

Command addConfigCommand(CLI::App& app);
Command addExportCommand(CLI::App& app);
Command addDemoCommand(CLI::App& app);
Command addScanCommand(CLI::App& app);
Command addSimCommand(CLI::App& app);
Command addHistoryCommand(CLI::App& app);
Command addCycleCommand(CLI::App& app);
Command addCalibrateCommand(CLI::App& app);
Command addTemplateCommand(CLI::App& app);
Command addEvalCommand(CLI::App& app);
Command addServeCommand(CLI::App& app);
Command addReplayCommand(CLI::App& app);

}  // namespace pickcell
