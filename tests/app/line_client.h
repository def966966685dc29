#pragma once
// The robot's side of the cell server in tests: a blocking line client on
// loopback with a receive timeout, as a robot controller would use.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

namespace pickcell::testing {

// The port of a server's "READY <address>:<port>" line, -1 if there is none.
inline int readyPort(const std::string& ready_line) {
    const auto colon = ready_line.rfind(':');
    return colon == std::string::npos ? -1 : std::atoi(ready_line.c_str() + colon + 1);
}

class Client {
  public:
    explicit Client(int port) {
        fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<uint16_t>(port));
        ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
        connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    }
    ~Client() { close(); }
    void close() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }
    bool connected() const { return connected_; }
    void sendRaw(const std::string& bytes) {
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
            if (n <= 0) return;
            done += static_cast<std::size_t>(n);
        }
    }
    // The next reply line, or "" after the timeout.
    std::string line(std::chrono::milliseconds timeout = std::chrono::milliseconds(3000)) {
        const auto until = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            const auto nl = buf_.find('\n');
            if (nl != std::string::npos) {
                std::string l = buf_.substr(0, nl);
                buf_.erase(0, nl + 1);
                return l;
            }
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                until - std::chrono::steady_clock::now());
            if (left.count() <= 0) return "";
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
            char tmp[4096];
            const ssize_t n = ::recv(fd_, tmp, sizeof tmp, 0);
            if (n <= 0) return "";
            buf_.append(tmp, static_cast<std::size_t>(n));
        }
    }
    std::string ask(const std::string& request) {
        sendRaw(request + "\n");
        return line();
    }
    std::string ask(const std::string& request, std::chrono::milliseconds timeout) {
        sendRaw(request + "\n");
        return line(timeout);
    }
    nlohmann::json askJson(const std::string& request) {
        return nlohmann::json::parse(ask(request));
    }

  private:
    int fd_ = -1;
    bool connected_ = false;
    std::string buf_;
};

}  // namespace pickcell::testing
