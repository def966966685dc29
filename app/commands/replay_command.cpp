// `pickcell replay`: the pick cycle offline over recordings, organised PCDs
// and SICK JSON height maps. One result folder per input, a summary table
// (terminal and summary.csv). Deterministic: the same inputs give byte-
// identical result folders and summary (timings go to timings.json only).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "app/cell/cell_calibration.h"
#include "app/cell/pick_cycle.h"
#include "app/commands/cell_files.h"
#include "app/commands/command.h"
#include "core/atomic_file.h"
#include "core/cloud_io.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

struct ReplayRow {
    std::string input;
    std::string result;  // folder name under --out
    bool ok = false;
    int clusters = 0;
    int selected = 0;
    int picks = 0;
    std::string message = "not replayed";
};

bool isScanFile(const fs::path& p) {
    const std::string ext = lowerCaseExtension(p.string());
    return fs::is_regular_file(p) && (ext == ".pcd" || ext == ".json");
}

// The inputs a command-line argument stands for: a recording folder, a .pcd or
// .json file, or a folder of them (direct entries in name order; a cycle folder
// of `serve` counts by its recording/). Anything else is kept as an input of
// its own, so that it fails with a message in the summary.
std::vector<std::string> expandInput(const std::string& arg) {
    const fs::path p(arg);
    if (!fs::is_directory(p) || isRecording(arg)) return {arg};
    std::vector<fs::path> entries;
    for (const fs::directory_entry& e : fs::directory_iterator(p)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    std::vector<std::string> out;
    for (const fs::path& e : entries) {
        if (fs::is_directory(e) && isRecording(e.string())) {
            out.push_back(e.string());
        } else if (fs::is_directory(e) && isRecording((e / "recording").string())) {
            out.push_back((e / "recording").string());
        } else if (isScanFile(e)) {
            out.push_back(e.string());
        }
    }
    if (out.empty()) out.push_back(arg);  // fails: "not a recording, .pcd or .json"
    return out;
}

// Result folder name: the recording's folder (its parent for serve's
// cycle-NNNN/recording) or the file's stem; made unique in input order.
std::string resultName(const std::string& input, std::set<std::string>& taken) {
    fs::path p = fs::path(input).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    std::string name = p.stem().string();
    if (name == "recording" && p.has_parent_path()) name = p.parent_path().filename().string();
    if (name.empty() || name == "." || name == "..") name = "input";
    std::string unique = name;
    for (int k = 2; taken.count(unique); ++k) unique = name + "-" + std::to_string(k);
    taken.insert(unique);
    return unique;
}

ReplayRow replayOne(const std::string& input, const std::string& dir, const CellModels& models,
                    const CellConfig& config, double unit_to_mm) {
    ReplayRow row;
    row.input = input;
    RangeMap map;
    try {
        if (!fs::exists(input)) throw FileError(input, "no such file or folder");
        if (!isRecording(input) && !isScanFile(input)) {
            throw FileError(input, "not a recording folder, organised .pcd or SICK .json");
        }
        map = calibratedMap(loadRangeMap(input, unit_to_mm), models.sensor);
    } catch (const Error& e) {
        row.message = e.what();
        return row;
    }
    const CycleOutcome cycle = runPickCycle(map, models, config, input);
    row.clusters = cycle.segmentation.counts.clusters;
    row.selected = cycle.segmentation.counts.selected;
    row.message = cycle.message;
    if (!cycle.ok) return row;
    writeCycleOutputs(cycle, map, config.outputs, dir);
    row.picks = static_cast<int>(cycle.report.picks.size());
    row.ok = true;
    return row;
}

// A CSV field: quoted when it holds a comma, quote or newline.
std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string summaryCsv(const std::vector<ReplayRow>& rows) {
    std::string csv = "input,result,status,clusters,selected,picks,message\n";
    for (const ReplayRow& r : rows) {
        csv += csvField(r.input) + "," + csvField(r.ok ? r.result : "") + "," +
               (r.ok ? "ok" : "failed") + "," + std::to_string(r.clusters) + "," +
               std::to_string(r.selected) + "," + std::to_string(r.picks) + "," +
               csvField(r.message) + "\n";
    }
    return csv;
}

void printSummary(const std::vector<ReplayRow>& rows) {
    std::printf("%-28s %-6s %8s %8s %5s  %s\n", "result", "status", "clusters", "selected", "picks",
                "message");
    for (const ReplayRow& r : rows) {
        std::printf("%-28.28s %-6s %8d %8d %5d  %s\n", (r.ok ? r.result : r.input).c_str(),
                    r.ok ? "ok" : "FAILED", r.clusters, r.selected, r.picks, r.message.c_str());
    }
}

// A progress bar on stderr, only when stderr is a terminal (never in logs).
class Progress {
  public:
    explicit Progress(std::size_t total) : total_(total), on_(::isatty(STDERR_FILENO) == 1) {}
    void show(std::size_t done, const std::string& what) const {
        if (!on_) return;
        constexpr int kWidth = 30;
        const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
        std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu %s", std::string(filled, '#').c_str(),
                     std::string(kWidth - filled, '.').c_str(), done, total_, what.c_str());
        std::fflush(stderr);
    }
    void clear() const {
        if (on_) std::fprintf(stderr, "\r\033[K");
    }

  private:
    std::size_t total_;
    bool on_;
};

}  // namespace

Command addReplayCommand(CLI::App& app) {
    struct Options {
        std::vector<std::string> inputs;
        CellFiles files;
        std::string out, unit = "mm";
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand(
        "replay", "Run the pick cycle offline over recordings, organised PCDs or SICK JSON");
    cmd.parser->add_option("inputs", opt->inputs, "Recordings, .pcd, .json, or folders of them")
        ->required();
    addCellFileOptions(*cmd.parser, opt->files);
    cmd.parser->add_option("--out", opt->out, "Output folder: one folder per input, summary.csv")
        ->required();
    cmd.parser->add_option("--unit", opt->unit, "Length unit of replayed PCDs")
        ->check(CLI::IsMember({"mm", "m"}));
    cmd.run = [opt]() -> int {
        const CellConfig config = loadConfigOrDefaults(opt->files.config);
        const CellModels models = loadCellModels(opt->files, config);
        const double unit_to_mm = opt->unit == "m" ? 1000.0 : 1.0;

        std::vector<std::string> inputs;
        for (const std::string& arg : opt->inputs) {
            for (std::string& in : expandInput(arg)) inputs.push_back(std::move(in));
        }
        std::error_code ec;
        fs::create_directories(opt->out, ec);
        if (ec) throw FileError(opt->out, "cannot create the output folder: " + ec.message());

        const auto t0 = std::chrono::steady_clock::now();
        const Progress progress(inputs.size());
        std::set<std::string> names;
        std::vector<ReplayRow> rows;
        for (std::size_t i = 0; i < inputs.size(); ++i) {
            progress.show(i, inputs[i]);
            const std::string name = resultName(inputs[i], names);
            ReplayRow row = replayOne(inputs[i], (fs::path(opt->out) / name).string(), models,
                                      config, unit_to_mm);
            row.result = name;
            if (!row.ok) {
                progress.clear();
                // FileError messages name the input already.
                spdlog::error("replay: {}", row.message.rfind(inputs[i], 0) == 0
                                                ? row.message
                                                : inputs[i] + ": " + row.message);
            }
            rows.push_back(std::move(row));
        }
        progress.show(inputs.size(), "");
        progress.clear();
        writeFileAtomically((fs::path(opt->out) / "summary.csv").string(), summaryCsv(rows));
        printSummary(rows);
        int failed = 0;
        for (const ReplayRow& r : rows) failed += r.ok ? 0 : 1;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("\n%zu inputs, %d failed, %.1f s; wrote %s/summary.csv\n", rows.size(), failed,
                    s, opt->out.c_str());
        return failed == 0 ? kExitOk : kExitFailure;
    };
    return cmd;
}

}  // namespace pickcell
