// Recognition from no start (bench/matching/README.md): on the paper's workload
// (13 separated clusters x 8 templates, workload.h), pickcell's coarse yaw sweep +
// grid ICP + OF/EF ranking against OpenCV's PPF3DDetector (Drost et al. point-pair
// features, opencv_contrib surface_matching) + its ICP, both identifying each
// cluster among all templates and estimating its pose. Same clusters, same
// template points and normals, same run; accuracy against the ground truth next
// to the time. PPF training is offline in a cell (like template authoring) and is
// reported apart from recognition.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <opencv2/surface_matching.hpp>
#include <string>

#include "common/bench_json.h"
#include "common/bench_timing.h"
#include "common/ppf_cloud.h"
#include "matching/match.h"
#include "workload.h"

using namespace pickcell;
using bench::Clock;

namespace {

using bench::median;
using bench::msSince;
using bench::processCpuMs;
double maxOf(const std::vector<double>& v) {
    return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

// N x 6 float rows (x y z nx ny nz), the layout ppf_match_3d reads, from the cells
// of a view that have a normal: both methods see the same points and normals.
// Every kStride-th row and column only (0.9 x 1.2 mm): PPF quantises its input
// at 5 % of the model diameter (~1.5 mm here) anyway, but its training time grows
// much faster than the input (pitfalls.md): the 18 000-cell box template did not
// train in a minute, every 3rd row and column took 68 s, every 6th 2.4-3 s.
constexpr int kStride = 6;
// Per-cluster outcome of one method: identified template and pose.
struct Outcome {
    int template_index = -1;
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();
};

struct Accuracy {
    int correct = 0, within_bound = 0, asymmetric = 0;
    std::vector<double> mm, deg;
    std::string outside;  // "cluster part mm/deg" of each pose over the bound
};

// Identification against the placed part; pose error only for parts without
// symmetry (a symmetric part's yaw is not defined), as in bench_matching.
Accuracy score(const bench::Workload& w, const std::vector<Outcome>& out) {
    Accuracy a;
    for (std::size_t c = 0; c < w.placed.size(); ++c) {
        const int t = out[c].template_index;
        if (t < 0 || w.templates[t].part != w.parts[w.placed[c].part].name) continue;
        ++a.correct;
        if (w.templates[t].symmetry.kind != Symmetry::Kind::kNone) continue;
        double mm, deg;
        bench::poseError(out[c].T_world_part, w.placed[c].T_world_part, mm, deg);
        ++a.asymmetric;
        a.within_bound += mm <= 1.0 && deg <= 1.0;  // the false-pick bound of eval
        if (mm > 1.0 || deg > 1.0) {
            char buf[96];
            std::snprintf(buf, sizeof buf, " #%zu %s %.2f mm / %.2f deg;", c,
                          w.templates[t].part.c_str(), mm, deg);
            a.outside += buf;
        }
        a.mm.push_back(mm), a.deg.push_back(deg);
    }
    return a;
}

bench::json accuracyJson(const Accuracy& a, std::size_t clusters) {
    return {{"identified_correctly", a.correct},  {"clusters", clusters},
            {"asymmetric_correct", a.asymmetric}, {"within_1mm_1deg", a.within_bound},
            {"median_error_mm", median(a.mm)},    {"median_error_deg", median(a.deg)},
            {"max_error_mm", maxOf(a.mm)},        {"max_error_deg", maxOf(a.deg)}};
}

void printRow(const char* method, double wall, double cpu, const Accuracy& a, std::size_t n) {
    std::printf("| %s | %.0f | %.0f | %d / %zu | %d / %d | %.3f | %.3f | %.2f | %.2f |\n", method,
                wall, cpu, a.correct, n, a.within_bound, a.asymmetric, median(a.mm), median(a.deg),
                maxOf(a.mm), maxOf(a.deg));
}

}  // namespace

int main(int argc, char** argv) {
    bench::JsonReport report("recognition_bench", argc, argv);
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
    const bench::Workload w = bench::makeWorkload(13, 8);
    const std::size_t n = w.placed.size();
    MatchingParams params;
    params.threads = 1;  // OpenCV's PPF is not threaded in Debian's build (pitfalls.md)

    // pickcell: coarse + fine + disparity + ranking over all 104 pairs.
    const bench::TimedMatch timed = bench::timedMatch(w, params, repeats);
    const MatchResult& r = timed.result;
    const std::vector<double>& wall = timed.wall_ms;
    const std::vector<double>& cpu = timed.cpu_ms;
    std::vector<Outcome> ours(n);
    for (std::size_t c = 0; c < n; ++c) {
        if (!r.clusters[c].assigned) continue;
        ours[c] = {r.clusters[c].pick.template_index, r.clusters[c].pick.T_world_part};
    }

    // PPF: one detector per template, trained on the template's points and normals
    // (its own grid), sampling 5 % of the model diameter (OpenCV's sample default).
    std::vector<cv::Mat> models;
    std::vector<std::unique_ptr<cv::ppf_match_3d::PPF3DDetector>> detectors;
    const auto t_train = Clock::now();
    const double c_train = processCpuMs();
    for (const Template& t : w.templates) {
        models.push_back(
            bench::toPpfCloud(makeClusterView(t.map, validCells(t.map), params), kStride));
        detectors.push_back(std::make_unique<cv::ppf_match_3d::PPF3DDetector>(0.05, 0.05));
        const auto a = Clock::now();
        detectors.back()->trainModel(models.back());
        std::fprintf(stderr, "PPF trained %s (%d points) in %.0f ms\n", t.part.c_str(),
                     models.back().rows, msSince(a));
    }
    const double train_wall = msSince(t_train), train_cpu = processCpuMs() - c_train;
    std::vector<cv::Mat> scenes;
    for (const CellIndices& cells : w.scene.clusters) {
        scenes.push_back(bench::toPpfCloud(makeClusterView(w.scene.map, cells, params), kStride));
    }
    // Each cluster against each template: PPF votes, its ICP refines the 5 best
    // hypotheses, the lowest ICP residual over all templates wins (PPF has no
    // overlap test of its own; the residual is its measure of fit).
    std::vector<Outcome> theirs(n), theirs_known(n);  // known: given the right template
    std::vector<double> ppf_wall, ppf_cpu;
    const int ppf_repeats = std::max(1, repeats / 3);  // ~10x slower than ours
    for (int k = 0; k < ppf_repeats; ++k) {
        const auto a = Clock::now();
        const double c0 = processCpuMs();
        for (std::size_t c = 0; c < n; ++c) {
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t t = 0; t < detectors.size(); ++t) {
                std::vector<cv::ppf_match_3d::Pose3DPtr> poses;
                detectors[t]->match(scenes[c], poses, 1.0 / 5.0, 0.05);
                if (poses.empty()) continue;
                poses.resize(std::min<std::size_t>(poses.size(), 5));
                cv::ppf_match_3d::ICP icp(100, 0.005f, 2.5f, 8);
                icp.registerModelToScene(models[t], scenes[c], poses);
                double best_t = std::numeric_limits<double>::infinity();
                for (const auto& p : poses) {
                    if (p->residual >= best_t) continue;  // 1e10 on failure (pitfalls.md)
                    best_t = p->residual;
                    Eigen::Matrix4d m;
                    for (int i = 0; i < 4; ++i)
                        for (int j = 0; j < 4; ++j) m(i, j) = p->pose(i, j);
                    if (static_cast<int>(t) == w.placed[c].part) {
                        theirs_known[c] = {static_cast<int>(t), Eigen::Isometry3d(m)};
                    }
                    if (best_t < best)
                        best = best_t, theirs[c] = {static_cast<int>(t), Eigen::Isometry3d(m)};
                }
            }
        }
        ppf_wall.push_back(msSince(a)), ppf_cpu.push_back(processCpuMs() - c0);
    }

    const Accuracy ao = score(w, ours), at = score(w, theirs), ak = score(w, theirs_known);
    std::printf(
        "\nrecognition from no start: %zu clusters x %zu templates = %zu pairs, 1 thread\n"
        "(PPF trained in %.0f ms wall / %.0f ms CPU for the %zu templates, not counted below)\n",
        n, w.templates.size(), n * w.templates.size(), train_wall, train_cpu, w.templates.size());
    std::printf(
        "| method | median wall ms | median CPU ms | correct part | asymmetric within 1 mm / 1° | "
        "median err mm | median err deg | max err mm | max err deg |\n"
        "|---|---|---|---|---|---|---|---|---|\n");
    printRow("pickcell coarse + grid ICP + OF/EF", median(wall), median(cpu), ao, n);
    printRow("OpenCV PPF3DDetector + ICP", median(ppf_wall), median(ppf_cpu), at, n);
    printRow("OpenCV PPF + ICP, pose given the right template (same run)", NAN, NAN, ak, n);
    std::printf(
        "| paper (Core i5-3350P) | 7800 | - | 13 / 13 (of its scene) | - | - | - | - | - |\n");
    std::printf("over 1 mm / 1°: pickcell%s PPF (given template)%s\n",
                ao.outside.empty() ? " none;" : ao.outside.c_str(),
                ak.outside.empty() ? " none" : ak.outside.c_str());
    std::printf("PPF / pickcell: %.1fx wall, %.1fx CPU\n", median(ppf_wall) / median(wall),
                median(ppf_cpu) / median(cpu));

    bench::json ppf = bench::method("OpenCV PPF3DDetector + ICP", median(ppf_wall), median(ppf_cpu),
                                    accuracyJson(at, n));
    ppf["train_ms"] = train_wall;
    ppf["accuracy_given_template"] = accuracyJson(ak, n);
    ppf["runs"] = ppf_repeats;
    bench::json mine = bench::method("pickcell coarse + fine + ranking", median(wall), median(cpu),
                                     accuracyJson(ao, n));
    mine["runs"] = repeats;
    report.add(
        "recognition from no start, 13 clusters x 8 templates",
        {{"clusters", n}, {"templates", w.templates.size()}, {"pairs", n * 8}, {"threads", 1}},
        mine, {ppf}, bench::paperWorkload());
    return 0;
}
