#include <spdlog/spdlog.h>

#include "app/commands/command.h"

namespace pickcell {

Command addPendingCommand(CLI::App& app, const std::string& name, const std::string& what) {
    Command cmd;
    cmd.parser = app.add_subcommand(name, what + " [not built yet]");
    cmd.parser->allow_extras();  // its options are not defined yet; never fail on them
    cmd.run = [name] {
        spdlog::error("'pickcell {}' is not built yet in this version; nothing was done", name);
        return kExitNotBuilt;
    };
    return cmd;
}

}  // namespace pickcell
