#pragma once
// A server run as its own process for a test: started with its stdout on a
// pipe, its first line (e.g. "READY ...") read, killed if the test leaves it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace pickcell::testing {

class ServedProcess {
  public:
    // argv[0] is the executable's path. first_line() is empty if it printed nothing.
    explicit ServedProcess(std::vector<std::string> argv) {
        int fd[2];
        if (pipe(fd) != 0) return;
        pid_ = fork();
        if (pid_ == 0) {
            dup2(fd[1], STDOUT_FILENO);
            close(fd[0]);
            std::vector<char*> args;
            for (std::string& a : argv) args.push_back(a.data());
            args.push_back(nullptr);
            execv(args[0], args.data());
            _exit(127);
        }
        close(fd[1]);
        out_ = fdopen(fd[0], "r");
        char line[256] = {0};
        if (out_ && fgets(line, sizeof line, out_)) first_line_ = line;
    }
    ~ServedProcess() {
        if (pid_ > 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
        if (out_) fclose(out_);
    }
    ServedProcess(const ServedProcess&) = delete;
    ServedProcess& operator=(const ServedProcess&) = delete;

    const std::string& firstLine() const { return first_line_; }
    pid_t pid() const { return pid_; }

    // Sends SIGTERM and waits; the exit status as waitpid gives it, -1 if not running.
    int terminate() {
        if (pid_ <= 0 || kill(pid_, SIGTERM) != 0) return -1;
        int status = 0;
        if (waitpid(pid_, &status, 0) != pid_) return -1;
        pid_ = -1;
        return status;
    }

  private:
    pid_t pid_ = -1;
    FILE* out_ = nullptr;
    std::string first_line_;
};

}  // namespace pickcell::testing
