#include "app/server/cycle_history.h"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

#include "core/clock.h"
#include "core/error.h"

namespace pickcell {
namespace {

constexpr const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS cycles (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    time_utc    TEXT    NOT NULL,
    cycle       INTEGER NOT NULL,
    source      TEXT    NOT NULL,
    ok          INTEGER NOT NULL,
    error       TEXT    NOT NULL,
    picks       INTEGER NOT NULL,
    total_ms    REAL    NOT NULL,
    picks_json  TEXT    NOT NULL,
    stages_json TEXT    NOT NULL
);)";

// Frees a prepared statement on every path out.
struct Statement {
    sqlite3_stmt* s = nullptr;
    ~Statement() { sqlite3_finalize(s); }
};

}  // namespace

CycleHistory::CycleHistory(const std::string& path) : path_(path) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
        const std::string err = db_ ? sqlite3_errmsg(db_) : "out of memory";
        sqlite3_close(db_);
        db_ = nullptr;
        throw FileError(path, "cannot open the cycle history: " + err);
    }
    sqlite3_busy_timeout(db_, 2000);
    char* err = nullptr;
    if (sqlite3_exec(db_, kSchema, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : "unknown error";
        sqlite3_free(err);
        sqlite3_close(db_);
        db_ = nullptr;
        throw FileError(path, "not a pickcell cycle history: " + msg);
    }
}

CycleHistory::~CycleHistory() { sqlite3_close(db_); }

void CycleHistory::append(const CycleReport& r) {
    nlohmann::json picks = nlohmann::json::array();
    for (const RobotPick& p : r.picks) {
        const Eigen::Vector3d t = p.T_robot_part.translation();
        picks.push_back({{"id", p.id}, {"part", p.part}, {"x", t.x()}, {"y", t.y()}, {"z", t.z()}});
    }
    nlohmann::json stages(r.stage_ms);
    double total = 0.0;
    for (const auto& [name, ms] : r.stage_ms) total += ms;

    Statement st;
    const char* sql =
        "INSERT INTO cycles (time_utc, cycle, source, ok, error, picks, total_ms, picks_json, "
        "stages_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)";
    if (sqlite3_prepare_v2(db_, sql, -1, &st.s, nullptr) != SQLITE_OK) {
        throw FileError(path_, std::string("cycle history: ") + sqlite3_errmsg(db_));
    }
    const std::string time = utcNowIso8601(), picks_text = picks.dump(),
                      stages_text = stages.dump();
    sqlite3_bind_text(st.s, 1, time.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st.s, 2, r.cycle);
    sqlite3_bind_text(st.s, 3, r.source.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st.s, 4, r.ok ? 1 : 0);
    sqlite3_bind_text(st.s, 5, r.ok ? "" : r.error.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st.s, 6, static_cast<int>(r.picks.size()));
    sqlite3_bind_double(st.s, 7, total);
    sqlite3_bind_text(st.s, 8, picks_text.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st.s, 9, stages_text.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.s) != SQLITE_DONE) {
        throw FileError(path_,
                        std::string("cannot append to the cycle history: ") + sqlite3_errmsg(db_));
    }
}

std::vector<HistoryEntry> CycleHistory::last(int n) const {
    Statement st;
    const char* sql =
        "SELECT id, time_utc, cycle, source, ok, error, picks, total_ms, picks_json, stages_json "
        "FROM cycles ORDER BY id DESC LIMIT ?";
    if (sqlite3_prepare_v2(db_, sql, -1, &st.s, nullptr) != SQLITE_OK) {
        throw FileError(path_, std::string("cycle history: ") + sqlite3_errmsg(db_));
    }
    sqlite3_bind_int(st.s, 1, n);
    auto text = [&](int col) {
        const unsigned char* t = sqlite3_column_text(st.s, col);
        return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
    };
    std::vector<HistoryEntry> out;
    int rc;
    while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
        HistoryEntry e;
        e.row_id = sqlite3_column_int64(st.s, 0);
        e.time_utc = text(1);
        e.cycle = sqlite3_column_int(st.s, 2);
        e.source = text(3);
        e.ok = sqlite3_column_int(st.s, 4) != 0;
        e.error = text(5);
        e.picks = sqlite3_column_int(st.s, 6);
        e.total_ms = sqlite3_column_double(st.s, 7);
        e.picks_json = text(8);
        e.stages_json = text(9);
        out.push_back(std::move(e));
    }
    if (rc != SQLITE_DONE) {
        throw FileError(path_,
                        std::string("cannot read the cycle history: ") + sqlite3_errmsg(db_));
    }
    return out;
}

}  // namespace pickcell
