#include "app/cell/cell_session.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/cell/cell_calibration.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

// out_dir/cycles.sqlite, the folder created first (the history needs it).
std::string historyPath(const std::string& out_dir) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) throw FileError(out_dir, "cannot create the output folder: " + ec.message());
    return (fs::path(out_dir) / "cycles.sqlite").string();
}

}  // namespace

Acquisition acquireScan(ProfileCamera& camera) {
    Acquisition a;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string address = camera.params().address;
    if (!camera.isOpen()) {
        const CameraStatus status = camera.open();
        if (!status.ok()) {
            camera.close();
            a.message = "camera " + address + ": " + status.message;
            return a;
        }
    }
    ScanResult scan = camera.grabScan();
    a.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!scan.ok()) {
        // Whatever went wrong (lost, incomplete, no scan), the next cycle starts
        // from a fresh connection; close() never blocks on a dead camera.
        camera.close();
        a.message = "scan from " + address + ": " + scan.message;
        return a;
    }
    a.recording = std::move(scan.recording);
    a.map = std::move(scan.map);
    a.source = "gige://" + address + " " + camera.identity().serial;
    a.ok = true;
    a.message = "scanned";
    return a;
}

void appendCycle(CycleHistory& history, CycleReport& report) {
    const std::vector<HistoryEntry> previous = history.last(1);
    report.cycle = previous.empty() ? 1 : previous.front().cycle + 1;
    history.append(report);
}

CellSession::CellSession(CellConfig config, CellModels models, SessionParams params,
                         AcquireFn acquire, TakenFn taken)
    : config_(std::move(config)),
      models_(std::move(models)),
      params_(std::move(params)),
      acquire_(std::move(acquire)),
      taken_(std::move(taken)),
      history_(historyPath(params_.out_dir)) {}

std::string CellSession::cycleDir(int n) const {
    char name[32];
    std::snprintf(name, sizeof name, "cycle-%04d", n);
    return (fs::path(params_.out_dir) / name).string();
}

CycleReport CellSession::runCycle() {
    {
        // A failed cycle leaves no pick to report as taken.
        std::lock_guard<std::mutex> lock(mutex_);
        last_picks_.clear();
    }
    Acquisition scan = acquire_();
    if (!scan.ok) {
        CycleReport report;
        report.error = scan.message;
        report.calibration = models_.calibration;
        report.stage_ms["acquire"] = scan.ms;
        appendCycle(history_, report);
        spdlog::warn("cycle {}: {}", report.cycle, report.error);
        return report;
    }
    // A camera's map is built block by block; a simulated bin's comes from its recording.
    const RangeMap map = calibratedMap(
        scan.map.empty() ? toRangeMap(scan.recording) : std::move(scan.map), models_.sensor);
    CycleOutcome cycle = runPickCycle(map, models_, config_, scan.source);
    cycle.report.stage_ms["acquire"] = scan.ms;
    appendCycle(history_, cycle.report);
    const std::string dir = cycleDir(cycle.report.cycle);
    if (params_.save_recordings) {
        saveRecording(scan.recording, (fs::path(dir) / "recording").string());
        if (scan.truth) sim::saveTruth(*scan.truth, (fs::path(dir) / "recording").string());
    }
    if (!cycle.ok) {
        spdlog::warn("cycle {}: {}", cycle.report.cycle, cycle.message);
        return cycle.report;
    }
    writeCycleOutputs(cycle, map, config_.outputs, dir);
    std::map<int, CellIndices> picks;
    for (std::size_t i = 0; i < cycle.report.picks.size(); ++i) {
        const Pick& p = cycle.matching.picks[i];
        picks[cycle.report.picks[i].id] =
            cycle.segmentation.clusters[static_cast<std::size_t>(cycle.selected[p.cluster])].cells;
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        last_picks_ = std::move(picks);
    }
    spdlog::info("cycle {}: {} -> {}", cycle.report.cycle, cycle.message, dir);
    return cycle.report;
}

std::string CellSession::picked(const RobotPick& pick) {
    CellIndices cells;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = last_picks_.find(pick.id);
        if (it == last_picks_.end()) return "pick " + std::to_string(pick.id) + " is unknown";
        cells = it->second;
    }
    spdlog::info("pick {} ({}) taken", pick.id, pick.part);
    return taken_ ? taken_(cells) : std::string();
}

}  // namespace pickcell
