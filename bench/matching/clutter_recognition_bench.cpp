// Recognition in clutter (bench/matching/README.md): on the simulator's seeded piles
// (the scenes `pickcell eval` scores), pickcell's whole pick cycle (segmentation,
// matching, ranking) against OpenCV's PPF3DDetector (Drost et al. point-pair
// features, opencv_contrib surface_matching) + its ICP run on the whole scene from
// no start. Same scans, same templates, same plate model, same run; every returned
// pose is judged against the simulator's truth with eval's 1 mm / 1° bound.
//
//   clutter_recognition_bench [SCENES=5] [PARTS=10] [SEED=1] [--templates DIR] [--stride N]
//                             [--json FILE]
//
// Without --templates the template database is authored from the part models into
// a fresh temporary folder (what `pickcell eval` does on its first run), and removed.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/surface_matching.hpp>
#include <set>
#include <string>

#include "app/cell/evaluation.h"
#include "app/cell/overlay.h"
#include "app/cell/part_templates.h"
#include "app/cell/pick_cycle.h"
#include "app/cell/truth_check.h"
#include "common/bench_json.h"
#include "common/bench_timing.h"
#include "common/ppf_cloud.h"
#include "core/recording.h"
#include "matching/cluster_view.h"
#include "segmentation/plate.h"
#include "sim/physics.h"
#include "sim/render.h"

namespace fs = std::filesystem;
using namespace pickcell;
using bench::Clock;
using bench::median;
using bench::msSince;
using bench::processCpuMs;

namespace {

// PPF gets every kDefaultStride-th row and column of the grids (1.2 mm at the sensor's
// 0.15 mm pitch, still finer than PPF's own quantisation at 5 % of the model
// diameter, 1-3 mm for these parts). PPF's training time grows much faster than
// its input and erratically (flat faces fill its hash table): every 6th row and
// column, recognition_bench's stride, took 132 s for the 24 templates here, one
// l_bracket face alone 23 s; every 8th 36 s.
constexpr int kDefaultStride = 8;  // --stride N
// Hypotheses per template refined by PPF's ICP: a template may be in a pile more
// than once, so more than recognition_bench's 5 for one cluster.
constexpr int kHypothesesPerTemplate = 8;
// Two detections sharing more than this share of the smaller footprint are one.
constexpr double kSameDetectionShare = 0.5;

// One pose a method returned, judged against the truth.
struct Verdict {
    bool ok = false;
    std::string reason;  // of a false one: eval's reasons, plus "duplicate" (PPF)
    double mm = 0.0, deg = 0.0;
};

struct Tally {
    int detections = 0, correct = 0;
    std::map<std::string, int> false_by_reason;
    std::vector<double> mm, deg;  // of the correct ones
    void add(const Verdict& v) {
        ++detections;
        if (v.ok) {
            ++correct;
            mm.push_back(v.mm), deg.push_back(v.deg);
        } else {
            ++false_by_reason[v.reason];
        }
    }
    void merge(const Tally& o) {
        detections += o.detections, correct += o.correct;
        for (const auto& [r, n] : o.false_by_reason) false_by_reason[r] += n;
        mm.insert(mm.end(), o.mm.begin(), o.mm.end());
        deg.insert(deg.end(), o.deg.begin(), o.deg.end());
    }
    int falses() const { return detections - correct; }
    std::string reasons() const {
        std::string s;
        for (const auto& [r, n] : false_by_reason)
            s += (s.empty() ? "" : ", ") + r + " " + std::to_string(n);
        return s.empty() ? "-" : s;
    }
};

// A PPF detection: the truth-independent part (what the method returned).
struct Detection {
    int template_index = -1;
    double residual = 0.0;  // of PPF's ICP
    double support = 0.0;   // share of the posed template points on the scene surface
    Eigen::Isometry3d T_world_model = Eigen::Isometry3d::Identity();
    CellIndices footprint;  // scene cells under the posed template points, sorted
};

// A PPF pose against the truth, as eval's checkPick judges a pick, without a
// cluster: correct when the nearest true part of that name is within the bound
// (symmetry-aware) and not covered. A false one gets eval's reason from the parts
// under its footprint: mostly no part, another part, or the right kind of part.
Verdict judgeDetection(const sim::GroundTruth& truth, const std::string& part, const Detection& d,
                       const PickTolerance& tol, std::set<int>& taken) {
    Verdict v;
    int nearest = -1;
    PoseError best{std::numeric_limits<double>::infinity(), 0.0};
    for (const sim::PartTruth& p : truth.parts) {
        if (p.name != part) continue;
        const PoseError e = poseError(d.T_world_model, p.T_world_part, p.symmetries);
        if (e.translation_mm < best.translation_mm) best = e, nearest = p.id;
    }
    const bool within = nearest >= 0 && best.translation_mm < tol.translation_mm &&
                        best.rotation_deg < tol.rotation_deg;
    if (within && truth.parts[static_cast<std::size_t>(nearest)].pickable) {
        if (!taken.insert(nearest).second) {
            v.reason = "duplicate";
            return v;
        }
        v.ok = true, v.mm = best.translation_mm, v.deg = best.rotation_deg;
        return v;
    }
    const int under = majorityPart(truth, d.footprint);
    if (within || (under >= 0 && truth.parts[static_cast<std::size_t>(under)].name == part &&
                   !truth.parts[static_cast<std::size_t>(under)].pickable)) {
        v.reason = "covered part";
    } else if (under < 0) {
        v.reason = "no part";
    } else if (truth.parts[static_cast<std::size_t>(under)].name != part) {
        v.reason = "wrong part";
    } else {
        v.reason = "pose error";
    }
    return v;
}

// The scene cells under the posed template points, and the share of those points
// on the scene's object surface there (within kSupportMm along z): a hypothesis
// check OpenCV's PPF does not have, added as the simplest verification.
constexpr double kSupportMm = 1.0;
void placeOnScene(const RangeMap& map, const std::vector<char>& object, const cv::Mat& model,
                  const Eigen::Isometry3d& T, Detection& d) {
    int supported = 0;
    for (int i = 0; i < model.rows; ++i) {
        const float* m = model.ptr<float>(i);
        const Eigen::Vector3d p = T * Eigen::Vector3d(m[0], m[1], m[2]);
        const cv::Point2d px = worldToPixel(map, p);
        const int c = static_cast<int>(std::lround(px.x)), r = static_cast<int>(std::lround(px.y));
        if (r < 0 || c < 0 || r >= map.rows() || c >= map.cols()) continue;
        const CellIndex k = map.index(r, c);
        d.footprint.push_back(k);
        supported +=
            object[static_cast<std::size_t>(k)] && std::abs(map[k].z - p.z()) <= kSupportMm;
    }
    std::sort(d.footprint.begin(), d.footprint.end());
    d.footprint.erase(std::unique(d.footprint.begin(), d.footprint.end()), d.footprint.end());
    d.support = model.rows ? static_cast<double>(supported) / model.rows : 0.0;
}

double sharedShare(const CellIndices& a, const CellIndices& b) {
    std::size_t n = 0;
    for (std::size_t i = 0, j = 0; i < a.size() && j < b.size();) {
        if (a[i] < b[j])
            ++i;
        else if (b[j] < a[i])
            ++j;
        else
            ++n, ++i, ++j;
    }
    const std::size_t smaller = std::min(a.size(), b.size());
    return smaller ? static_cast<double>(n) / static_cast<double>(smaller) : 0.0;
}

// Best first by `better`, one detection per footprint: a hypothesis sharing most
// of its cells with a better one is the same detection and is dropped.
template <class Better>
std::vector<Detection> suppress(std::vector<Detection> hyps, Better better) {
    std::stable_sort(hyps.begin(), hyps.end(), better);
    std::vector<Detection> kept;
    for (Detection& h : hyps) {
        const bool same = std::any_of(kept.begin(), kept.end(), [&](const Detection& d) {
            return sharedShare(h.footprint, d.footprint) > kSameDetectionShare;
        });
        if (!same) kept.push_back(std::move(h));
    }
    return kept;
}

double maxOf(const std::vector<double>& v) {
    return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

bench::json tallyJson(const Tally& t, int pickable) {
    return {{"detections", t.detections},
            {"correct", t.correct},
            {"false", t.falses()},
            {"false_by_reason", t.false_by_reason},
            {"pickable_parts", pickable},
            {"median_error_mm", median(t.mm)},
            {"median_error_deg", median(t.deg)},
            {"max_error_mm", maxOf(t.mm)},
            {"max_error_deg", maxOf(t.deg)}};
}

void printRow(const std::string& method, double wall, double cpu, const Tally& t, int pickable) {
    std::printf("| %s | %.0f | %.0f | %d | %d | %d (%s) | %d | %.3f | %.3f | %.3f | %.3f |\n",
                method.c_str(), wall, cpu, t.detections, t.correct, t.falses(), t.reasons().c_str(),
                pickable, median(t.mm), median(t.deg), maxOf(t.mm), maxOf(t.deg));
}

}  // namespace

int main(int argc, char** argv) {
    bench::JsonReport report("clutter_recognition_bench", argc, argv);
    std::string templates_dir;
    int stride = kDefaultStride;
    std::vector<const char*> pos;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--templates") == 0 && i + 1 < argc)
            templates_dir = argv[++i];
        else if (std::strcmp(argv[i], "--stride") == 0 && i + 1 < argc)
            stride = std::max(1, std::atoi(argv[++i]));
        else
            pos.push_back(argv[i]);
    }
    const int scenes = pos.size() > 0 ? std::max(1, std::atoi(pos[0])) : 5;
    const int parts = pos.size() > 1 ? std::max(1, std::atoi(pos[1])) : 10;
    const uint64_t seed0 = pos.size() > 2 ? std::strtoull(pos[2], nullptr, 10) : 1;

    // The cell as `pickcell eval` sets it up (default cell.yaml, simulated plate,
    // templates from the part models), on one thread: Debian's PPF is not threaded.
    CellConfig config;
    config.matching.threads = 1;
    config.filter.threads = 1;
    const SegmentationParams seg = segmentationParams(config);
    const sim::PartLibrary library = sim::PartLibrary::standard();
    const sim::SensorParams sensor;
    const PlateFit plate = simulatedPlate(sensor, config.plate, seed0);
    if (!plate.ok) {
        std::fprintf(stderr, "plate calibration failed: %s\n", plate.message.c_str());
        return 1;
    }
    bool temporary = false;
    if (templates_dir.empty()) {
        char tmpl[] = "/tmp/pickcell-clutter-templates-XXXXXX";
        if (!mkdtemp(tmpl)) {
            std::perror("mkdtemp");
            return 1;
        }
        templates_dir = tmpl, temporary = true;
    }
    const auto t_author = Clock::now();
    const TemplateDatabase db =
        simulatorTemplates(templates_dir, library, sensor, plate.model, seg, 1);
    const double author_ms = msSince(t_author);
    const CellModels models = modelsFrom(db, plate.model);
    const std::size_t n_templates = models.templates.size();

    // PPF: one detector per template on the template's points and normals (the
    // normals pickcell's matcher computes), trained offline and timed apart.
    std::vector<cv::Mat> ppf_models;
    std::vector<std::unique_ptr<cv::ppf_match_3d::PPF3DDetector>> detectors;
    const auto t_train = Clock::now();
    for (const Template& t : models.templates) {
        ppf_models.push_back(bench::toPpfCloud(
            makeClusterView(t.map, validCells(t.map), config.matching), stride, true));
        detectors.push_back(std::make_unique<cv::ppf_match_3d::PPF3DDetector>(0.05, 0.05));
        const auto a = Clock::now();
        detectors.back()->trainModel(ppf_models.back());
        std::fprintf(stderr, "PPF trained %s#%d (%d points) in %.0f ms\n", t.part.c_str(), t.id,
                     ppf_models.back().rows, msSince(a));
    }
    const double train_ms = msSince(t_train);

    sim::DropParams drop;
    drop.parts = parts;
    const EvaluationParams eval;
    Tally ours, ppf_residual_k, ppf_support_k, ppf_support_pickable;
    std::vector<double> our_wall, our_cpu, ppf_wall, ppf_cpu;
    int pickable = 0;
    std::vector<double> scene_points;
    for (int s = 0; s < scenes; ++s) {
        const uint64_t seed = seed0 + static_cast<uint64_t>(s);
        const sim::SceneResult scene = sim::generateScene(library, drop, seed);
        const sim::RenderResult rendered = sim::render(scene.scene, library, sensor, seed);
        if (scene.scene.parts.empty() || !rendered.ok) {
            std::fprintf(stderr, "scene %llu failed: %s %s\n",
                         static_cast<unsigned long long>(seed), scene.message.c_str(),
                         rendered.message.c_str());
            return 1;
        }
        const sim::GroundTruth& truth = rendered.truth;
        const RangeMap map = toRangeMap(rendered.recording);
        int scene_pickable = 0;
        for (const sim::PartTruth& p : truth.parts) scene_pickable += p.pickable ? 1 : 0;
        pickable += scene_pickable;

        // pickcell: the pick cycle eval runs, its picks judged by eval's checkPick.
        auto a = Clock::now();
        double c0 = processCpuMs();
        const CycleOutcome cycle = runPickCycle(map, models, config, "sim");
        our_wall.push_back(msSince(a)), our_cpu.push_back(processCpuMs() - c0);
        if (!cycle.ok) {
            std::fprintf(stderr, "scene %llu: cycle failed: %s\n",
                         static_cast<unsigned long long>(seed), cycle.message.c_str());
            return 1;
        }
        Tally ours_scene;
        for (const JudgedPick& j : judgePicks(cycle, truth, eval)) {
            Verdict v;
            v.ok = j.false_reason.empty(), v.reason = j.false_reason;
            v.mm = j.error_mm, v.deg = j.error_deg;
            ours.add(v), ours_scene.add(v);
            if (!v.ok) {
                std::printf(
                    "  seed %llu pickcell false pick %d: %s (truth %s), %s, %.3f mm / %.3f deg\n",
                    static_cast<unsigned long long>(seed), j.pick_id, j.picked_as.c_str(),
                    j.truth.c_str(), j.false_reason.c_str(), j.error_mm, j.error_deg);
            }
        }
        const int k = static_cast<int>(cycle.matching.picks.size());

        // PPF: the plate removed with pickcell's own plate step, normals as the
        // matcher computes them, every template voted over the whole scene, its ICP
        // on each template's best hypotheses.
        a = Clock::now();
        c0 = processCpuMs();
        const PlateSubtraction objects = subtractPlate(map, models.plate, seg.plate);
        std::vector<char> object(map.cells().size(), 0);
        for (CellIndex i : objects.object_cells) object[static_cast<std::size_t>(i)] = 1;
        const cv::Mat cloud = bench::toPpfCloud(
            makeClusterView(map, objects.object_cells, config.matching), stride, true);
        scene_points.push_back(cloud.rows);
        std::vector<Detection> hyps;
        for (std::size_t t = 0; t < n_templates; ++t) {
            std::vector<cv::ppf_match_3d::Pose3DPtr> poses;
            detectors[t]->match(cloud, poses, 1.0 / 5.0, 0.05);
            if (poses.empty()) continue;
            poses.resize(std::min<std::size_t>(poses.size(), kHypothesesPerTemplate));
            cv::ppf_match_3d::ICP icp(100, 0.005f, 2.5f, 8);
            icp.registerModelToScene(ppf_models[t], cloud, poses);
            for (const auto& p : poses) {
                if (p->residual >= 1e9) continue;  // ICP failure (pitfalls.md)
                Eigen::Matrix4d m;
                for (int i = 0; i < 4; ++i)
                    for (int j = 0; j < 4; ++j) m(i, j) = p->pose(i, j);
                const Eigen::Isometry3d T_world_template(m);
                Detection d;
                d.template_index = static_cast<int>(t);
                d.residual = p->residual;
                d.T_world_model = T_world_template * models.T_template_model[t];
                placeOnScene(map, object, ppf_models[t], T_world_template, d);
                hyps.push_back(std::move(d));
            }
        }
        // Two rankings of the same hypotheses: PPF's own measure of fit (lowest ICP
        // residual first, as recognition_bench identifies), and the support check.
        const std::vector<Detection> by_residual = suppress(
            hyps, [](const Detection& x, const Detection& y) { return x.residual < y.residual; });
        const std::vector<Detection> by_support = suppress(
            hyps, [](const Detection& x, const Detection& y) { return x.support > y.support; });
        ppf_wall.push_back(msSince(a)), ppf_cpu.push_back(processCpuMs() - c0);

        // Detection budgets, no threshold tuned on these scenes: as many as pickcell
        // picked in the scene, and as many as the truth has pickable parts.
        auto judgeBest = [&](const std::vector<Detection>& ranked, int budget) {
            Tally t;
            std::set<int> taken;
            for (std::size_t i = 0; i < ranked.size() && static_cast<int>(i) < budget; ++i) {
                const std::string& part = models.templates[ranked[i].template_index].part;
                t.add(judgeDetection(truth, part, ranked[i], eval.tolerance, taken));
            }
            return t;
        };
        const Tally res_k = judgeBest(by_residual, k), sup_k = judgeBest(by_support, k),
                    sup_p = judgeBest(by_support, scene_pickable);
        ppf_residual_k.merge(res_k), ppf_support_k.merge(sup_k), ppf_support_pickable.merge(sup_p);
        std::printf(
            "scene %d/%d seed %llu: %zu parts, %d pickable | pickcell %d picks, %d correct, "
            "%.0f ms | PPF %d scene points, %zu hypotheses, correct of best %d by residual %d, "
            "by support %d, of best %d by support %d, %.0f ms\n",
            s + 1, scenes, static_cast<unsigned long long>(seed), truth.parts.size(),
            scene_pickable, k, ours_scene.correct, our_wall.back(), cloud.rows, hyps.size(), k,
            res_k.correct, sup_k.correct, scene_pickable, sup_p.correct, ppf_wall.back());
        std::fflush(stdout);
    }
    if (temporary) fs::remove_all(templates_dir);

    std::printf(
        "\nrecognition in clutter: %d simulated piles x %d parts (seeds %llu-%llu), %zu templates, "
        "1 thread\n(templates authored in %.0f ms; PPF trained in %.0f ms on every %dth row and "
        "column: not counted below)\n",
        scenes, parts, static_cast<unsigned long long>(seed0),
        static_cast<unsigned long long>(seed0 + scenes - 1), n_templates, author_ms, train_ms,
        stride);
    std::printf(
        "| method | median wall ms / scene | median CPU ms | detections | correct | false (by "
        "reason) | pickable parts | median err mm | median err deg | max err mm | max err deg |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n");
    printRow("pickcell cycle (segmentation + matching)", median(our_wall), median(our_cpu), ours,
             pickable);
    printRow("OpenCV PPF + ICP, K lowest residual, K = pickcell's picks", median(ppf_wall),
             median(ppf_cpu), ppf_residual_k, pickable);
    printRow("OpenCV PPF + ICP, K best support, K = pickcell's picks (same run)", median(ppf_wall),
             median(ppf_cpu), ppf_support_k, pickable);
    printRow("OpenCV PPF + ICP, K best support, K = pickable parts (same run)", median(ppf_wall),
             median(ppf_cpu), ppf_support_pickable, pickable);
    std::printf("PPF / pickcell: %.1fx wall, %.1fx CPU\n", median(ppf_wall) / median(our_wall),
                median(ppf_cpu) / median(our_cpu));

    const bench::json input = {{"scenes", scenes},
                               {"parts_per_scene", parts},
                               {"seed", seed0},
                               {"templates", n_templates},
                               {"threads", 1},
                               {"ppf_stride", stride},
                               {"ppf_scene_points_median", median(scene_points)},
                               {"templates_authored_ms", author_ms},
                               {"ppf_train_ms", train_ms}};
    bench::json mine = bench::method("pickcell pick cycle", median(our_wall), median(our_cpu),
                                     tallyJson(ours, pickable));
    auto peer = [&](const std::string& name, const Tally& t) {
        return bench::method("OpenCV PPF3DDetector + ICP, " + name, median(ppf_wall),
                             median(ppf_cpu), tallyJson(t, pickable));
    };
    std::vector<bench::json> peers = {
        peer("lowest ICP residual, K = pickcell's picks", ppf_residual_k),
        peer("best support, K = pickcell's picks", ppf_support_k),
        peer("best support, K = pickable parts", ppf_support_pickable)};
    report.add("recognition in clutter, " + std::to_string(scenes) + " sim piles x " +
                   std::to_string(parts) + " parts",
               input, mine, peers);
    return 0;
}
