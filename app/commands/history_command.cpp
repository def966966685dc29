#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/commands/command.h"
#include "app/server/cycle_history.h"
#include "core/error.h"

namespace pickcell {

Command addHistoryCommand(CLI::App& app) {
    struct Options {
        std::string dir = "pickcell-out";
        int count = 20;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("history", "List the last cycles of an output folder");
    cmd.parser->add_option("--out", opt->dir, "Output folder holding cycles.sqlite")
        ->capture_default_str();
    cmd.parser->add_option("-n,--count", opt->count, "How many cycles")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    cmd.run = [opt]() -> int {
        const std::string path = (std::filesystem::path(opt->dir) / "cycles.sqlite").string();
        if (!std::filesystem::exists(path)) throw FileError(path, "no cycle history here");
        const CycleHistory history(path);
        std::printf("%-20s %6s  %-24s %-4s %5s %9s  %s\n", "time (UTC)", "cycle", "source", "ok",
                    "picks", "total ms", "error");
        for (const HistoryEntry& e : history.last(opt->count)) {
            std::printf("%-20s %6d  %-24.24s %-4s %5d %9.1f  %s\n", e.time_utc.c_str(), e.cycle,
                        e.source.c_str(), e.ok ? "yes" : "no", e.picks, e.total_ms,
                        e.error.c_str());
        }
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
