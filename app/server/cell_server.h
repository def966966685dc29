#pragma once
// The cell server: a TCP line protocol for a robot or PLC (docs/robot-protocol.md).
//
// One I/O thread multiplexes every connection with poll(); cycles run on a
// worker thread, so PING, STATUS and BUSY answers never wait for a scan. The
// reply to TRIGGER goes to the connection that asked, when the cycle is done.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "app/server/cycle_report.h"
#include "app/server/protocol.h"

namespace pickcell {

struct CellServerOptions {
    std::string address = "127.0.0.1";  // listen address (IPv4)
    int port = 5020;                    // 0 = any free port (tests)
    ReplyFormat default_format = ReplyFormat::kJson;
    RotationConvention rotation = RotationConvention::kZyxDeg;
    std::size_t max_line_bytes = 4096;  // longer lines get an error reply and are discarded
    int max_clients = 32;
};

class CellServer {
  public:
    // run_cycle runs one pick cycle (on the worker thread). on_picked tells the
    // cell that the robot removed a pick of the last result; it returns an
    // error message, empty on success.
    using CycleFn = std::function<CycleReport()>;
    using PickedFn = std::function<std::string(const RobotPick&)>;

    CellServer(CellServerOptions options, CycleFn run_cycle, PickedFn on_picked);
    ~CellServer();
    CellServer(const CellServer&) = delete;
    CellServer& operator=(const CellServer&) = delete;

    // Binds and starts serving; throws Error naming the address on failure.
    void start();
    // Stops accepting, waits for a running cycle, closes every connection.
    void stop();
    int port() const { return bound_port_; }  // the real port after start()

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int bound_port_ = 0;
};

}  // namespace pickcell
