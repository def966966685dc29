// `pickcell eval`: the pipeline on N seeded ground-truth scenes, scored
// against the simulator's truth (docs/evaluation.md). The metrics are a
// function of the seed; only the timings vary from run to run.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cell/evaluation.h"
#include "app/cell/part_templates.h"
#include "app/cell/pick_cycle.h"
#include "app/cell/sim_bin.h"
#include "app/cell/truth_check.h"
#include "app/commands/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/recording.h"
#include "sim/physics.h"
#include "sim/render.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

// Parts dropped per scene for each clutter level.
int partsFor(const std::string& clutter) {
    if (clutter == "low") return 6;
    if (clutter == "high") return 14;
    return 10;
}

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> out;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
        if (!item.empty()) out.push_back(item);
    }
    return out;
}

// -v: every part split over several clusters, every pickable part that is
// not found, and every covered part with a selected cluster (each piece's
// cells, whether selected, its mean height, box, occluders, and what joined
// or reviewed it; the parts over a covered one and by how many cells), and
// every review that identified its cluster, so segmentation's misses can be
// looked at.
void logSplitParts(const CycleOutcome& cycle, const sim::GroundTruth& truth,
                   const SceneScore& score) {
    const std::vector<SegmentedCluster>& clusters = cycle.segmentation.clusters;
    std::vector<int> unselected_index(clusters.size(), -1);
    for (std::size_t h = 0; h < cycle.unselected.size(); ++h)
        unselected_index[static_cast<std::size_t>(cycle.unselected[h])] = static_cast<int>(h);
    // Every review that identified its cluster, against the truth.
    for (std::size_t h = 0; h < cycle.unselected.size(); ++h) {
        const std::vector<std::string>& outcomes = cycle.matching.review_outcomes;
        if (h >= outcomes.size() || outcomes[h].find("(OF ") == std::string::npos) continue;
        const int k = cycle.unselected[h];
        const int part = majorityPart(truth, clusters[static_cast<std::size_t>(k)].cells);
        spdlog::debug(
            "  review of cluster {}: truth {}{}: {}", k,
            part >= 0 ? truth.parts[static_cast<std::size_t>(part)].name : "no part",
            part >= 0 && !truth.parts[static_cast<std::size_t>(part)].pickable ? " (covered)" : "",
            outcomes[h]);
    }
    std::vector<std::vector<int>> pieces(truth.parts.size());
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        const int part = majorityPart(truth, clusters[k].cells);
        if (part >= 0) pieces[static_cast<std::size_t>(part)].push_back(static_cast<int>(k));
    }
    for (std::size_t p = 0; p < pieces.size(); ++p) {
        const bool missed = truth.parts[p].pickable && !score.found[p];
        bool covered_selected = false;  // a covered part with a selected cluster
        for (int k : pieces[p]) {
            const SegmentedCluster& c = clusters[static_cast<std::size_t>(k)];
            covered_selected |= !truth.parts[p].pickable && c.selected && c.joined_into < 0;
        }
        if (!missed && !covered_selected && pieces[p].size() < 2) continue;
        std::string list;
        for (int k : pieces[p]) {
            const SegmentedCluster& c = clusters[static_cast<std::size_t>(k)];
            std::string by;
            for (int o : c.occluded_by) by += " " + std::to_string(o);
            std::string joined =
                c.joined_into >= 0 ? fmt::format(", joined to {}", c.joined_into) : "";
            const int h = unselected_index[static_cast<std::size_t>(k)];
            if (c.joined_into < 0 && h >= 0 &&
                h < static_cast<int>(cycle.matching.review_outcomes.size()))
                joined += ", review: " + cycle.matching.review_outcomes[h];
            list += fmt::format(" [{}: {} cells{}, z {:.1f}, rows {}-{} cols {}-{}{}{}{}]", k,
                                c.cells.size(), c.selected ? " sel" : "", c.mean_z_mm,
                                c.box.row_min, c.box.row_max, c.box.col_min, c.box.col_max,
                                by.empty() ? "" : ", under", by, joined);
        }
        if (pieces[p].empty()) {  // where its cells went: clusters holding >= 5 % of them
            for (std::size_t k = 0; k < clusters.size(); ++k) {
                int mine = 0;
                for (CellIndex i : clusters[k].cells)
                    mine += truth.labels[static_cast<std::size_t>(i)] == static_cast<int>(p);
                if (mine < 0.05 * truth.parts[p].visible_cells) continue;
                const int major = majorityPart(truth, clusters[k].cells);
                list += fmt::format(" (in {}: {} of its cells, {} cells of {}{})", k, mine,
                                    clusters[k].cells.size(),
                                    major >= 0 ? truth.parts[major].name : "no part",
                                    clusters[k].selected ? " sel" : "");
            }
        }
        const sim::PartTruth& t = truth.parts[p];
        std::string covered = t.pickable ? "" : ", covered by";
        for (std::size_t o = 0; o < t.occluded_by.size(); ++o)
            covered += fmt::format(" {} ({} cells)", t.occluded_by[o],
                                   o < t.occluded_by_cells.size() ? t.occluded_by_cells[o] : 0);
        spdlog::debug("  part {} {} ({} visible{}{}) pieces:{}", p, t.name, t.visible_cells,
                      covered, missed ? ", missed" : "", list);
    }
}

// How far a part is tipped from lying on a face: the angle between the world's
// vertical and the part axis closest to it (0 for a part flat on any face of a
// box-like model; a diagnostic, not a measure of stable poses).
double tiltDeg(const sim::PartTruth& t) {
    const Eigen::Matrix3d R = t.T_world_part.linear();
    const double c = R.row(2).cwiseAbs().maxCoeff();  // |z_world . axis_i|, best axis
    return std::acos(std::min(1.0, c)) * 180.0 / M_PI;
}

// Every candidate template of the true part with its pose error, the
// winner marked: do the scans of one face agree (pose_consensus_mm)?
void logCandidatePoses(const ClusterMatch& cm, const sim::PartTruth& truth,
                       const CellModels& models) {
    std::string line;
    for (const TemplateScore& ts : cm.scores) {
        const int t = ts.template_index;
        if (!ts.candidate || models.templates[t].part != truth.name) continue;
        const PoseError e = poseError(ts.T_world_part * models.T_template_model[t],
                                      truth.T_world_part, truth.symmetries);
        line +=
            fmt::format(" [#{} OF {:.1f} EF {:.3f}: {:.2f} mm {:.2f} deg{}]",
                        models.templates[t].id, ts.overlap_percent, ts.error_mm, e.translation_mm,
                        e.rotation_deg, t == cm.pick.template_index ? " winner" : "");
    }
    spdlog::debug("    candidates of {}:{}", truth.name, line);
}

// -v: every matched cluster's outcome (with its part's tilt and visible
// share, and the poses of its part's candidates) and every pick against the
// truth.
void logSceneDetail(const CycleOutcome& cycle, const sim::GroundTruth& truth,
                    const SceneScore& score, const CellModels& models) {
    logSplitParts(cycle, truth, score);
    for (std::size_t m = 0; m < cycle.matching.clusters.size(); ++m) {
        const ClusterMatch& cm = cycle.matching.clusters[m];
        const SegmentedCluster& sc =
            cycle.segmentation.clusters[static_cast<std::size_t>(cycle.selected[m])];
        const int part = majorityPart(truth, sc.cells);
        double best_of = 0.0;
        for (const TemplateScore& ts : cm.scores) best_of = std::max(best_of, ts.overlap_percent);
        std::string about = "(none)";
        if (part >= 0) {
            const sim::PartTruth& t = truth.parts[part];
            about = fmt::format("{}, tilt {:.0f} deg, {:.0f} % visible{}", t.name, tiltDeg(t),
                                100.0 * t.visible_fraction, t.pickable ? "" : ", covered");
        }
        spdlog::debug("  cluster {} ({} cells, truth {}): {}, best OF {:.1f}", m, sc.cells.size(),
                      about, cm.reason, best_of);
        if (part >= 0) logCandidatePoses(cm, truth.parts[part], models);
    }
    const std::vector<JudgedPick> judged = judgePicks(cycle, truth, EvaluationParams{});
    for (std::size_t i = 0; i < judged.size(); ++i) {
        const JudgedPick& c = judged[i];
        const Pick& p = cycle.matching.picks[i];
        const ClusterMatch& cm = cycle.matching.clusters[p.cluster];
        const CoverCheck& cover = cm.scores[p.template_index].cover;
        spdlog::debug(
            "  pick {}: {} (truth {}{}), {:.3f} mm, {:.3f} deg, OF {:.1f}, EF {:.3f}, "
            "covered {} through {} unseen {:.1f} % silhouette unseen {:.1f} %{}{} {}",
            c.pick_id, c.picked_as, c.truth, c.pickable ? "" : ", covered", c.error_mm, c.error_deg,
            p.overlap_percent, p.error_mm, cover.covered_cells, cover.seen_through_cells,
            cover.percentOfFootprint(cover.unseen_cells),
            100.0 * cover.silhouette_unseen_cells / std::max(1, cover.silhouette_cells),
            cm.joined_fragments ? " joined" : "",
            cm.reviewed >= 0 ? fmt::format(" reviewed (crowding {}, dark contact {})",
                                           cm.crowding_cells, cm.dark_contact_cells)
                             : "",
            c.false_reason);
    }
}

}  // namespace

Command addEvalCommand(CLI::App& app) {
    struct Options {
        int scenes = 20;
        uint64_t seed = 1;
        std::string parts;  // comma-separated part names; empty = all
        std::string clutter = "medium";
        double noise_mm = -1.0;  // < 0: the sensor default
        bool camera_path = false;
        std::string address = "127.0.0.1";
        std::string config, out = "eval-out", json, templates;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("eval", "Evaluate the pipeline on ground-truth scenes");
    cmd.parser->add_option("--scenes", opt->scenes, "Number of scenes")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    cmd.parser->add_option("--seed", opt->seed, "Seed of the first scene (scene i: seed + i)")
        ->capture_default_str();
    cmd.parser->add_option("--parts", opt->parts,
                           "Comma-separated part names dropped (default: every part)");
    cmd.parser->add_option("--clutter", opt->clutter, "Parts per scene: low 6, medium 10, high 14")
        ->check(CLI::IsMember({"low", "medium", "high"}))
        ->capture_default_str();
    cmd.parser->add_option("--noise", opt->noise_mm, "Range noise sigma in mm (default: sensor's)")
        ->check(CLI::Range(0.0, 5.0));
    cmd.parser->add_flag("--camera-path", opt->camera_path,
                         "Scan every scene through the GigE Vision path (loopback camera)");
    cmd.parser->add_option("--address", opt->address, "Loopback address of the simulated camera")
        ->capture_default_str();
    cmd.parser->add_option("--config", opt->config, "cell.yaml (default: built-in defaults)")
        ->check(CLI::ExistingFile);
    cmd.parser->add_option("--out", opt->out, "Output folder (templates, eval.json, failures/)")
        ->capture_default_str();
    cmd.parser->add_option("--json", opt->json, "Write the JSON here (default OUT/eval.json)");
    cmd.parser->add_option("--templates", opt->templates,
                           "Template database folder (default OUT/templates; authored if empty)");
    cmd.run = [opt]() -> int {
        const fs::path out(opt->out);
        const CellConfig config = opt->config.empty() ? CellConfig{} : loadCellConfig(opt->config);
        const SegmentationParams seg = segmentationParams(config);
        const sim::PartLibrary library = sim::PartLibrary::standard();
        const std::vector<std::string> kinds = splitList(opt->parts);
        for (const std::string& k : kinds) {
            if (!library.contains(k)) throw ConfigError("--parts: unknown part '" + k + "'");
        }
        sim::SensorParams sensor;
        const sim::SensorParams template_sensor = sensor;
        if (opt->noise_mm >= 0) sensor.noise_sigma_mm = opt->noise_mm;

        const PlateFit plate = simulatedPlate(template_sensor, config.plate, opt->seed);
        if (!plate.ok) throw Error("eval: plate calibration failed: " + plate.message);
        const std::string templates =
            opt->templates.empty() ? (out / "templates").string() : opt->templates;
        const TemplateDatabase db =
            simulatorTemplates(templates, library, template_sensor, plate.model, seg, 1);
        const CellModels models = modelsFrom(db, plate.model);

        sim::DropParams drop;
        drop.parts = partsFor(opt->clutter);
        std::vector<SceneScore> scores;
        for (int i = 0; i < opt->scenes; ++i) {
            const uint64_t seed = opt->seed + static_cast<uint64_t>(i);
            const sim::SceneResult scene = sim::generateScene(library, drop, seed, kinds);
            if (scene.scene.parts.empty())
                throw Error("eval: scene " + std::to_string(seed) +
                            ": generation failed: " + scene.message);
            const sim::RenderResult rendered = sim::render(scene.scene, library, sensor, seed);
            if (!rendered.ok)
                throw Error("eval: scene " + std::to_string(seed) +
                            ": rendering failed: " + rendered.message);
            Recording recording = rendered.recording;
            RangeMap map;
            std::string source = "sim seed " + std::to_string(seed);
            if (opt->camera_path) {
                SimulatedScan scan =
                    scanSimulated(rendered.recording, sensor, config.acquisition, opt->address);
                if (!scan.scan.ok()) throw Error("eval: scan failed: " + scan.scan.message);
                recording = std::move(scan.scan.recording);
                map = std::move(scan.scan.map);
                source = scan.source;
            } else {
                map = toRangeMap(recording);
            }
            const auto t0 = std::chrono::steady_clock::now();
            const CycleOutcome cycle = runPickCycle(map, models, config, source);
            SceneScore score = scoreCycle(cycle, rendered.truth, EvaluationParams{});
            score.cycle_ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            std::printf(
                "scene %3d/%d seed %llu: %d parts, %d pickable, %d found, %d picks, "
                "%zu false, %.0f ms%s\n",
                i + 1, opt->scenes, static_cast<unsigned long long>(seed), score.parts,
                score.pickable_parts, score.pickable_found, score.picks, score.false_picks.size(),
                score.cycle_ms,
                cycle.ok ? "" : ("  (cycle failed: " + cycle.message + ")").c_str());
            std::fflush(stdout);
            if (spdlog::should_log(spdlog::level::debug))
                logSceneDetail(cycle, rendered.truth, score, models);
            // A scene with a false pick is kept, to be replayed and looked at.
            if (!score.false_picks.empty() || !cycle.ok) {
                const fs::path dir = out / "failures" / ("seed-" + std::to_string(seed));
                saveRecording(recording, (dir / "recording").string());
                sim::saveTruth(rendered.truth, (dir / "recording").string());
                if (cycle.ok) writeCycleOutputs(cycle, map, config.outputs, dir.string());
            }
            scores.push_back(std::move(score));
        }

        nlohmann::json j = summaryJson(scores);
        j["seed"] = opt->seed;
        j["clutter"] = opt->clutter;
        j["parts_per_scene"] = drop.parts;
        j["camera_path"] = opt->camera_path;
        j["noise_sigma_mm"] = sensor.noise_sigma_mm;
        const std::string json_path = opt->json.empty() ? (out / "eval.json").string() : opt->json;
        if (!fs::path(json_path).parent_path().empty()) {
            fs::create_directories(fs::path(json_path).parent_path());
        }
        writeFileAtomically(json_path, j.dump(2) + "\n");
        std::cout << "\n" << summaryTable(scores) << "wrote " << json_path << "\n";
        return j["false_picks"].get<int>() == 0 && j["failed_cycles"].get<int>() == 0
                   ? kExitOk
                   : kExitFailure;
    };
    return cmd;
}

}  // namespace pickcell
