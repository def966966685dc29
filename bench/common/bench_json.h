#pragma once
// Machine-readable results of one benchmark executable (`--json FILE`), merged by
// scripts/run-benchmarks into bench/results/latest.json. One entry per measured
// case: its input, pickcell's median, each peer's median in the same run, and the
// ratio peer / pickcell (> 1: pickcell is faster), so a regression shows as a number.
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pickcell::bench {

using nlohmann::json;

// A measured method: wall and CPU medians in ms, optional accuracy fields.
inline json method(const std::string& name, double median_ms, double cpu_ms,
                   json accuracy = json::object()) {
    json m = {{"name", name}, {"median_ms", median_ms}, {"cpu_ms", cpu_ms}};
    if (!accuracy.empty()) m["accuracy"] = std::move(accuracy);
    return m;
}

class JsonReport {
  public:
    // Removes `--json FILE` from argv (so positional arguments keep their place).
    JsonReport(const std::string& bench, int& argc, char** argv) : bench_(bench) {
        int out = 1;
        for (int i = 1; i < argc; ++i) {
            if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
                path_ = argv[++i];
            } else {
                argv[out++] = argv[i];
            }
        }
        argc = out;
    }

    // One case. `peers` are measured in the same run; `reference` holds fixed figures
    // (the paper's) that are quoted, not measured, so they carry no ratio of their own
    // beyond reference_ratio = reference ms / pickcell ms.
    void add(const std::string& name, json input, json pickcell, std::vector<json> peers = {},
             json reference = nullptr) {
        const double ours = pickcell.value("median_ms", 0.0);
        for (json& p : peers) {
            const double theirs = p.value("median_ms", 0.0);
            p["ratio"] = ours > 0 ? json(theirs / ours) : json(nullptr);
        }
        json e = {{"bench", bench_},
                  {"name", name},
                  {"input", std::move(input)},
                  {"pickcell", std::move(pickcell)},
                  {"peers", peers}};
        if (!reference.is_null()) {
            if (ours > 0 && reference.contains("median_ms")) {
                reference["ratio"] = reference["median_ms"].get<double>() / ours;
            }
            e["reference"] = std::move(reference);
        }
        entries_.push_back(std::move(e));
    }

    // Written when the benchmark ends; nothing without --json.
    ~JsonReport() {
        if (path_.empty()) return;
        std::ofstream f(path_);
        f << json{{"bench", bench_}, {"entries", entries_}}.dump(2) << "\n";
    }

  private:
    std::string bench_, path_;
    json entries_ = json::array();
};

// The paper's fixed figures (docs method.md §5), quoted next to our medians.
inline json paperSegmentation() {
    return {{"name", "paper, Core i5-3350P"}, {"median_ms", 2000.0}, {"input", "~110 000 points"}};
}
inline json paperAlignment() {
    return {{"name", "paper, Core i5-3350P"}, {"median_ms", 70.0}, {"input", "one alignment"}};
}
inline json paperWorkload() {
    return {{"name", "paper, Core i5-3350P"},
            {"median_ms", 7800.0},
            {"input", "13 clusters x 8 templates"}};
}

}  // namespace pickcell::bench
