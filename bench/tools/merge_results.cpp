// Merges the JSON fragments the benchmark executables write with --json into one
// results file (bench/results/latest.json) with the machine it ran on. A C++ tool
// rather than a script: python3 and jq are not guaranteed on a Debian 12 install,
// nlohmann-json already is (scripts/install-deps).
//
//   merge_results OUT.json "LOAD_BEFORE" COMMIT FRAGMENT.json...
#include <sys/utsname.h>
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

using nlohmann::json;

namespace {

std::string firstLine(const std::string& path, const std::string& key) {
    std::ifstream f(path);
    for (std::string line; std::getline(f, line);) {
        if (key.empty()) return line;
        if (line.rfind(key, 0) == 0) {
            const auto colon = line.find(':');
            return colon == std::string::npos
                       ? line
                       : line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    }
    return "";
}

json loadAverage(const std::string& text) {
    std::istringstream in(text);
    double a = 0, b = 0, c = 0;
    if (!(in >> a >> b >> c)) return nullptr;
    return json{a, b, c};
}

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::cerr << "usage: merge_results OUT.json LOAD_BEFORE COMMIT FRAGMENT.json...\n";
        return 2;
    }
    utsname u{};
    uname(&u);
    json out;
    out["date"] = utcNow();
    out["commit"] = argv[3];
    out["machine"] = {{"nproc", std::thread::hardware_concurrency()},
                      {"cpu", firstLine("/proc/cpuinfo", "model name")},
                      {"kernel", std::string(u.sysname) + " " + u.release},
                      {"os", firstLine("/etc/debian_version", "")}};
    // Load before and after the run: the machine is shared, so figures of a loaded
    // run are to be read with it (ratios in one run hold better than wall times).
    out["load_average"] = {{"before", loadAverage(argv[2])},
                           {"after", loadAverage(firstLine("/proc/loadavg", ""))}};
    out["ratio"] = "peer median ms / pickcell median ms (> 1: pickcell faster)";
    json benchmarks = json::array();
    int failed = 0;
    for (int i = 4; i < argc; ++i) {
        std::ifstream f(argv[i]);
        try {
            const json frag = json::parse(f);
            for (const json& e : frag.at("entries")) benchmarks.push_back(e);
        } catch (const std::exception& e) {
            std::cerr << "merge_results: " << argv[i] << ": " << e.what() << "\n";
            ++failed;
        }
    }
    out["benchmarks"] = benchmarks;
    std::ofstream o(argv[1]);
    o << out.dump(2) << "\n";
    if (!o) {
        std::cerr << "merge_results: cannot write " << argv[1] << "\n";
        return 1;
    }
    std::cout << "wrote " << argv[1] << ": " << benchmarks.size() << " entries\n";
    return failed ? 1 : 0;
}
