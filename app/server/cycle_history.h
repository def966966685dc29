#pragma once
// Every cycle, appended to an SQLite database (cycles.sqlite in the output
// folder): when, from what, how long, what was picked, what went wrong.
#include <string>
#include <vector>

#include "app/server/cycle_report.h"

struct sqlite3;

namespace pickcell {

struct HistoryEntry {
    int64_t row_id = 0;
    std::string time_utc;  // ISO 8601
    int cycle = 0;
    std::string source;
    bool ok = false;
    std::string error;
    int picks = 0;
    double total_ms = 0.0;
    std::string picks_json;   // [{"id":..,"part":..,"x":..,"y":..,"z":..}, ...]
    std::string stages_json;  // {"stage": ms, ...}
};

class CycleHistory {
  public:
    // Opens or creates the database; throws FileError naming the file.
    explicit CycleHistory(const std::string& path);
    ~CycleHistory();
    CycleHistory(const CycleHistory&) = delete;
    CycleHistory& operator=(const CycleHistory&) = delete;

    void append(const CycleReport& report);
    std::vector<HistoryEntry> last(int n) const;  // newest first

  private:
    sqlite3* db_ = nullptr;
    std::string path_;
};

}  // namespace pickcell
