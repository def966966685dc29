// The robot's side of the cell server: a client on loopback, a scripted cycle.
#include "app/server/cell_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tests/app/line_client.h"

namespace pickcell {
namespace {

using namespace std::chrono_literals;
using testing::Client;

CycleReport twoPicks() {
    CycleReport r;
    r.ok = true;
    r.error.clear();
    r.source = "test";
    for (int id = 1; id <= 2; ++id) {
        RobotPick p;
        p.id = id;
        p.part = id == 1 ? "washer" : "hex_nut";
        p.template_id = p.part + "-top";
        p.overlap_percent = 91.5;
        p.error_mm = 0.04;
        p.T_robot_part.translation() = Eigen::Vector3d(100.0 * id, 20.0, 5.0);
        p.T_robot_part.linear() =
            Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        r.picks.push_back(p);
    }
    r.stage_ms["segment"] = 12.5;
    return r;
}

class Server : public ::testing::Test {
  protected:
    void SetUp() override { startServer(); }
    void startServer() {
        CellServerOptions o;
        o.port = 0;
        o.max_line_bytes = 1024;
        server_ = std::make_unique<CellServer>(
            o,
            [this] {
                ++cycles_started_;
                std::unique_lock<std::mutex> lock(gate_mutex_);
                gate_cv_.wait(lock, [this] { return open_gate_; });
                ++cycles_run_;
                if (fail_next_) return CycleReport{};  // pessimistic default: not ok
                return twoPicks();
            },
            [this](const RobotPick& p) {
                picked_.push_back(p.id);
                return std::string();
            });
        server_->start();
    }
    void closeGate() {
        std::lock_guard<std::mutex> lock(gate_mutex_);
        open_gate_ = false;
    }
    // Waits (up to 3 s) until the server has started `n` cycles.
    bool waitForCycleStart(int n) {
        for (int i = 0; i < 300 && cycles_started_ < n; ++i) std::this_thread::sleep_for(10ms);
        return cycles_started_ >= n;
    }
    void openGate() {
        std::lock_guard<std::mutex> lock(gate_mutex_);
        open_gate_ = true;
        gate_cv_.notify_all();
    }
    void TearDown() override {
        openGate();
        server_->stop();
    }

    std::unique_ptr<CellServer> server_;
    std::mutex gate_mutex_;
    std::condition_variable gate_cv_;
    bool open_gate_ = true;
    bool fail_next_ = false;
    std::atomic<int> cycles_run_{0};
    std::atomic<int> cycles_started_{0};
    std::vector<int> picked_;
};

TEST_F(Server, PingAndStatus) {
    Client c(server_->port());
    ASSERT_TRUE(c.connected());
    EXPECT_EQ(c.askJson("PING")["detail"], "PONG");
    const auto s = c.askJson("STATUS");
    EXPECT_EQ(s["state"], "idle");
    EXPECT_EQ(s["cycles"], 0);
    EXPECT_EQ(c.askJson("RESULT")["code"], "NO_RESULT");
}

TEST_F(Server, TriggerRepliesWithPicksThenPickedThenRetrigger) {
    Client c(server_->port());
    const auto r = c.askJson("TRIGGER");
    ASSERT_EQ(r["reply"], "picks") << r.dump();
    ASSERT_EQ(r["picks"].size(), 2u);
    EXPECT_EQ(r["picks"][0]["part"], "washer");
    EXPECT_DOUBLE_EQ(r["picks"][1]["pose"]["x"].get<double>(), 200.0);
    EXPECT_EQ(r["cycle"], 1);
    EXPECT_EQ(c.askJson("RESULT")["picks"].size(), 2u);
    EXPECT_EQ(c.askJson("PICKED 2")["detail"], "2");
    EXPECT_EQ(c.askJson("PICKED 2")["code"], "ALREADY_PICKED");
    EXPECT_EQ(c.askJson("PICKED 7")["code"], "UNKNOWN_PICK");
    EXPECT_EQ(picked_, std::vector<int>{2});
    EXPECT_EQ(c.askJson("TRIGGER")["cycle"], 2);
    EXPECT_EQ(cycles_run_, 2);
}

TEST_F(Server, CsvFormatIsFixedFields) {
    Client c(server_->port());
    EXPECT_EQ(c.ask("FORMAT CSV"), "OK,FORMAT,CSV");
    // zyx_deg: Rz(90) -> (90, 0, 0).
    EXPECT_EQ(c.ask("TRIGGER"),
              "PICKS,1,2,"
              "1,washer,100.0000,20.0000,5.0000,90.000000,0.000000,0.000000,91.50,0.0400,"
              "2,hex_nut,200.0000,20.0000,5.0000,90.000000,0.000000,0.000000,91.50,0.0400");
    EXPECT_EQ(c.ask("bogus"), "ERR,BAD_REQUEST,unknown command 'BOGUS'");
    EXPECT_EQ(c.ask("format json").substr(0, 1), "{");
}

TEST_F(Server, TriggerDuringACycleIsBusyAndPingStillAnswers) {
    closeGate();
    Client a(server_->port()), b(server_->port());
    a.sendRaw("TRIGGER\n");
    ASSERT_TRUE(waitForCycleStart(1));
    EXPECT_EQ(b.askJson("TRIGGER")["code"], "BUSY");
    EXPECT_EQ(b.askJson("PICKED 1")["code"], "BUSY");
    EXPECT_EQ(b.askJson("STATUS")["state"], "busy");
    EXPECT_EQ(b.askJson("PING")["detail"], "PONG");
    openGate();
    EXPECT_EQ(nlohmann::json::parse(a.line())["reply"], "picks");
    EXPECT_EQ(b.line(300ms), "");  // the reply goes only to the client that triggered
}

TEST_F(Server, BadInputGetsAnErrorAndTheConnectionStaysUp) {
    Client c(server_->port());
    EXPECT_EQ(c.askJson("")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("\x01\x02garbage\xff")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("TRIGGER now")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("PICKED")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("PICKED -3")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("PICKED 99999999999999")["code"], "BAD_REQUEST");
    EXPECT_EQ(c.askJson("FORMAT XML")["code"], "BAD_REQUEST");
    // A partial line waits for its end, in pieces.
    c.sendRaw("PI");
    EXPECT_EQ(c.line(200ms), "");
    c.sendRaw("NG\r\n");
    EXPECT_EQ(nlohmann::json::parse(c.line())["detail"], "PONG");
    // A 1 MB line: one TOO_LONG error, the rest discarded, then business as usual.
    c.sendRaw(std::string(1 << 20, 'A') + "\n");
    EXPECT_EQ(nlohmann::json::parse(c.line())["code"], "TOO_LONG");
    EXPECT_EQ(c.askJson("PING")["detail"], "PONG");
}

TEST_F(Server, FailedCycleIsAnErrorReplyAndNoPicks) {
    fail_next_ = true;
    Client c(server_->port());
    const auto r = c.askJson("TRIGGER");
    EXPECT_EQ(r["code"], "CYCLE");
    EXPECT_EQ(r["message"], "cycle not run");
    EXPECT_EQ(c.askJson("PICKED 1")["code"], "UNKNOWN_PICK");
    EXPECT_EQ(c.askJson("STATUS")["last_error"], "cycle not run");
}

TEST_F(Server, DisconnectMidCycleAndManyClients) {
    closeGate();
    {
        Client a(server_->port());
        a.sendRaw("TRIGGER\n");
        ASSERT_TRUE(waitForCycleStart(1));
    }  // gone before the reply
    openGate();
    std::vector<std::unique_ptr<Client>> clients;
    for (int i = 0; i < 20; ++i) clients.push_back(std::make_unique<Client>(server_->port()));
    for (auto& c : clients) EXPECT_EQ(c->askJson("PING")["detail"], "PONG");
    // The orphaned cycle finishes and counts.
    int cycles = 0;
    for (int i = 0; i < 300 && cycles < 1; ++i) {
        cycles = clients[3]->askJson("STATUS")["cycles"];
        if (cycles < 1) std::this_thread::sleep_for(10ms);
    }
    EXPECT_EQ(cycles, 1);
    Client q(server_->port());
    EXPECT_EQ(q.askJson("QUIT")["detail"], "bye");
    EXPECT_EQ(q.line(500ms), "");  // closed by the server
}

TEST(Rotation, ConventionsRebuildTheMatrix) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const double d = M_PI / 180.0;
    auto rot = [](const Eigen::Vector3d& axis, double a) { return Eigen::AngleAxisd(a, axis); };
    const auto zyx = rotationValues(R, RotationConvention::kZyxDeg);
    EXPECT_NEAR(zyx[0], 0.3 / d, 1e-9);
    EXPECT_NEAR(zyx[1], -0.5 / d, 1e-9);
    EXPECT_NEAR(zyx[2], 1.1 / d, 1e-9);
    const auto xyz = rotationValues(R, RotationConvention::kXyzDeg);
    const Eigen::Matrix3d Rxyz =
        (rot(Eigen::Vector3d::UnitX(), xyz[0] * d) * rot(Eigen::Vector3d::UnitY(), xyz[1] * d) *
         rot(Eigen::Vector3d::UnitZ(), xyz[2] * d))
            .toRotationMatrix();
    EXPECT_TRUE(Rxyz.isApprox(R, 1e-12));
    const auto q = rotationValues(R, RotationConvention::kQuaternion);
    EXPECT_GE(q[0], 0.0);
    EXPECT_TRUE(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix().isApprox(R, 1e-12));
    const auto v = rotationValues(R, RotationConvention::kRotVec);
    const Eigen::Vector3d rv(v[0], v[1], v[2]);
    EXPECT_TRUE(
        Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix().isApprox(R, 1e-12));
}

TEST(ServerStart, BindFailureNamesTheAddress) {
    CellServerOptions o;
    o.address = "not-an-ip";
    CellServer s(
        o, [] { return CycleReport{}; }, nullptr);
    try {
        s.start();
        FAIL() << "start() succeeded";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not-an-ip"), std::string::npos);
    }
}

}  // namespace
}  // namespace pickcell
