#include <spdlog/spdlog.h>

#include <iostream>

#include "app/cell_config.h"
#include "app/commands/command.h"
#include "core/params.h"

namespace pickcell {

Command addConfigCommand(CLI::App& app) {
    struct Options {
        bool print_defaults = false;
        std::string check;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("config", "Print the default cell.yaml or check a config file");
    cmd.parser->add_flag("--print-defaults", opt->print_defaults,
                         "Write the complete, commented default cell.yaml to stdout");
    cmd.parser->add_option("--check", opt->check, "Load and validate this cell.yaml")
        ->check(CLI::ExistingFile);
    cmd.run = [opt]() -> int {
        if (opt->print_defaults) {
            std::cout << defaultCellConfigYaml();
            return kExitOk;
        }
        if (!opt->check.empty()) {
            loadCellConfig(opt->check);  // throws ConfigError with the key on any problem
            std::cout << opt->check << ": OK\n";
            return kExitOk;
        }
        spdlog::error("config: give --print-defaults or --check FILE");
        return kExitUsage;
    };
    return cmd;
}

}  // namespace pickcell
