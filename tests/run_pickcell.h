#pragma once
// Runs the pickcell executable as a user would, capturing its output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pickcell::testing {

struct PickcellRun {
    int exit_code = -1;
    std::string output;  // stdout and stderr
};

// Any shell command, stdout and stderr captured.
inline PickcellRun runCommand(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    PickcellRun run;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return run;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), pipe)) run.output += buf.data();
    const int status = ::pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

inline PickcellRun runPickcell(const std::string& args) {
    return runCommand(std::string(PICKCELL_BINARY) + " " + args);
}

}  // namespace pickcell::testing
