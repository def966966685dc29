#include "app/server/cell_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "core/error.h"

namespace pickcell {
namespace {

struct Connection {
    int fd = -1;
    std::string in;           // bytes received, not yet a full line
    std::string out;          // bytes to send
    bool discarding = false;  // inside an oversized line: drop until newline
    bool closing = false;     // close once `out` is sent (QUIT)
    ReplyFormat format = ReplyFormat::kJson;
};

void setNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

}  // namespace

struct CellServer::Impl {
    CellServerOptions options;
    CycleFn run_cycle;
    PickedFn on_picked;

    int listen_fd = -1;
    int wake_fd = -1;  // eventfd: the worker finished, or stop() was called
    std::thread io_thread;
    std::atomic<bool> stopping{false};

    // Owned by the I/O thread.
    std::map<int, Connection> connections;  // by connection id
    int next_id = 1;
    CycleReport last;      // last finished cycle
    std::set<int> picked;  // pick ids of `last` already taken
    int cycles = 0;
    std::string last_error;

    // Shared with the worker.
    std::mutex mutex;
    std::thread worker;
    bool busy = false;
    bool finished = false;
    int requester = 0;  // connection id that sent TRIGGER
    CycleReport result;

    void ioLoop();
    void acceptClients();
    bool readFrom(int id, Connection& c);
    void handleLine(int id, Connection& c, const std::string& line);
    void startCycle(int id);
    void collectCycle();
    void send(Connection& c, const std::string& line) { c.out += line + "\n"; }
    bool isBusy() {
        std::lock_guard<std::mutex> lock(mutex);
        return busy;
    }
};

CellServer::CellServer(CellServerOptions options, CycleFn run_cycle, PickedFn on_picked)
    : impl_(std::make_unique<Impl>()) {
    impl_->options = std::move(options);
    impl_->run_cycle = std::move(run_cycle);
    impl_->on_picked = std::move(on_picked);
}

CellServer::~CellServer() { stop(); }

void CellServer::start() {
    Impl& s = *impl_;
    const std::string where = s.options.address + ":" + std::to_string(s.options.port);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(s.options.port));
    if (::inet_pton(AF_INET, s.options.address.c_str(), &addr.sin_addr) != 1) {
        throw Error("cell server: '" + s.options.address + "' is not an IPv4 address");
    }
    s.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(s.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(s.listen_fd, 16) != 0) {
        const std::string err = std::strerror(errno);
        ::close(s.listen_fd);
        s.listen_fd = -1;
        throw Error("cell server: cannot listen on " + where + ": " + err);
    }
    setNonBlocking(s.listen_fd);
    socklen_t len = sizeof addr;
    ::getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
    bound_port_ = ntohs(addr.sin_port);
    s.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    s.io_thread = std::thread([&s] { s.ioLoop(); });
}

void CellServer::stop() {
    Impl& s = *impl_;
    if (!s.io_thread.joinable()) return;
    s.stopping = true;
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(s.wake_fd, &one, sizeof one);
    s.io_thread.join();
    if (s.worker.joinable()) s.worker.join();
    for (auto& [id, c] : s.connections) ::close(c.fd);
    s.connections.clear();
    ::close(s.listen_fd);
    ::close(s.wake_fd);
    s.listen_fd = s.wake_fd = -1;
}

void CellServer::Impl::ioLoop() {
    while (!stopping) {
        std::vector<pollfd> fds = {{listen_fd, POLLIN, 0}, {wake_fd, POLLIN, 0}};
        std::vector<int> ids;
        for (auto& [id, c] : connections) {
            fds.push_back({c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
            ids.push_back(id);
        }
        if (::poll(fds.data(), fds.size(), 1000) < 0 && errno != EINTR) break;
        if (fds[1].revents & POLLIN) {
            uint64_t v;
            [[maybe_unused]] ssize_t n = ::read(wake_fd, &v, sizeof v);
            collectCycle();
        }
        if (fds[0].revents & POLLIN) acceptClients();
        for (std::size_t k = 0; k < ids.size(); ++k) {
            auto it = connections.find(ids[k]);
            if (it == connections.end()) continue;
            Connection& c = it->second;
            bool alive = !(fds[k + 2].revents & (POLLERR | POLLNVAL));
            if (alive && (fds[k + 2].revents & (POLLIN | POLLHUP))) alive = readFrom(ids[k], c);
            if (alive && !c.out.empty()) {
                const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
                if (n > 0)
                    c.out.erase(0, static_cast<std::size_t>(n));
                else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
                    alive = false;
            }
            if (alive && c.closing && c.out.empty()) alive = false;
            if (!alive) {
                ::close(c.fd);
                connections.erase(
                    it);  // a pending TRIGGER reply is dropped, the cycle still counts
            }
        }
    }
}

void CellServer::Impl::acceptClients() {
    for (;;) {
        const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) return;
        if (static_cast<int>(connections.size()) >= options.max_clients) {
            const std::string reply =
                formatErrorReply("FULL", "too many clients", options.default_format) + "\n";
            [[maybe_unused]] ssize_t n = ::send(fd, reply.data(), reply.size(), MSG_NOSIGNAL);
            ::close(fd);
            continue;
        }
        Connection c;
        c.fd = fd;
        c.format = options.default_format;
        connections.emplace(next_id++, std::move(c));
    }
}

// Reads what is there and handles every complete line. False: peer is gone.
bool CellServer::Impl::readFrom(int id, Connection& c) {
    char buf[4096];
    for (;;) {
        const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
        if (n == 0) return false;
        if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK;
        for (ssize_t i = 0; i < n; ++i) {
            const char ch = buf[i];
            if (ch == '\n') {
                if (!c.discarding) handleLine(id, c, c.in);
                c.in.clear();
                c.discarding = false;
            } else if (!c.discarding) {
                c.in.push_back(ch);
                if (c.in.size() > options.max_line_bytes) {
                    send(c, formatErrorReply("TOO_LONG",
                                             "line longer than " +
                                                 std::to_string(options.max_line_bytes) +
                                                 " bytes, ignored",
                                             c.format));
                    c.in.clear();
                    c.discarding = true;
                }
            }
        }
    }
}

void CellServer::Impl::handleLine(int id, Connection& c, const std::string& line) {
    std::string why;
    const std::optional<Request> req = parseRequest(line, &why);
    if (!req) {
        send(c, formatErrorReply("BAD_REQUEST", why, c.format));
        return;
    }
    switch (req->verb) {
        case Verb::kPing:
            send(c, formatOkReply("PING", "PONG", c.format));
            break;
        case Verb::kQuit:
            send(c, formatOkReply("QUIT", "bye", c.format));
            c.closing = true;
            break;
        case Verb::kFormat:
            c.format = req->format;
            send(c, formatOkReply("FORMAT", req->format == ReplyFormat::kJson ? "JSON" : "CSV",
                                  c.format));
            break;
        case Verb::kStatus:
            send(c, formatStatusReply(isBusy(), cycles, last_error, c.format));
            break;
        case Verb::kResult:
            if (cycles == 0) {
                send(c, formatErrorReply("NO_RESULT", "no cycle has run yet", c.format));
            } else {
                send(c, formatCycleReply("RESULT", last, c.format, options.rotation));
            }
            break;
        case Verb::kTrigger:
            if (isBusy()) {
                send(c, formatErrorReply("BUSY", "a cycle is running", c.format));
            } else {
                startCycle(id);
            }
            break;
        case Verb::kPicked: {
            if (isBusy()) {
                send(c, formatErrorReply("BUSY", "a cycle is running", c.format));
                break;
            }
            const RobotPick* pick = nullptr;
            for (const RobotPick& p : last.picks) {
                if (p.id == req->pick_id) pick = &p;
            }
            if (!last.ok || !pick) {
                send(c, formatErrorReply(
                            "UNKNOWN_PICK",
                            "pick " + std::to_string(req->pick_id) + " is not in the last result",
                            c.format));
            } else if (picked.count(pick->id)) {
                send(c,
                     formatErrorReply("ALREADY_PICKED",
                                      "pick " + std::to_string(pick->id) + " was reported already",
                                      c.format));
            } else {
                const std::string error = on_picked ? on_picked(*pick) : std::string();
                if (!error.empty()) {
                    send(c, formatErrorReply("PICKED_FAILED", error, c.format));
                } else {
                    picked.insert(pick->id);
                    send(c, formatOkReply("PICKED", std::to_string(pick->id), c.format));
                }
            }
            break;
        }
    }
}

void CellServer::Impl::startCycle(int id) {
    if (worker.joinable()) worker.join();  // the previous cycle's thread has finished
    {
        std::lock_guard<std::mutex> lock(mutex);
        busy = true;
        finished = false;
        requester = id;
    }
    worker = std::thread([this] {
        CycleReport report;
        try {
            report = run_cycle();
        } catch (const std::exception& e) {
            report.ok = false;
            report.error = e.what();
        }
        {
            std::lock_guard<std::mutex> lock(mutex);
            result = std::move(report);
            finished = true;
        }
        const uint64_t one = 1;
        [[maybe_unused]] ssize_t n = ::write(wake_fd, &one, sizeof one);
    });
}

void CellServer::Impl::collectCycle() {
    int to = 0;
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (!finished) return;
        finished = false;
        busy = false;
        to = requester;
        last = std::move(result);
    }
    // A cycle function that numbers its cycles (the cell's history, which
    // outlives a server restart) keeps its number; otherwise count from 1.
    ++cycles;
    if (last.cycle <= 0) last.cycle = cycles;
    last_error = last.ok ? "" : last.error;
    picked.clear();
    auto it = connections.find(to);
    if (it != connections.end()) {
        send(it->second, formatCycleReply("TRIGGER", last, it->second.format, options.rotation));
    }
}

}  // namespace pickcell
