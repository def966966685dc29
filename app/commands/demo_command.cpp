// `pickcell demo`: what `make demo` runs. One full pick cycle through the real
// GigE Vision path: a seeded bin scene is simulated, served in-process as a
// GigE Vision profile camera on loopback, scanned by ProfileCamera, segmented
// and matched against templates made from the simulator's part models; the
// pick table is printed beside the ground truth.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cell/evaluation.h"
#include "app/cell/part_templates.h"
#include "app/cell/pick_cycle.h"
#include "app/cell/sim_bin.h"
#include "app/commands/command.h"
#include "core/error.h"
#include "sim/physics.h"
#include "sim/render.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

Command addDemoCommand(CLI::App& app) {
    struct Options {
        std::string out = "demo-out";
        uint64_t seed = 7;
        int parts = 10;
        std::string address = "127.0.0.1";
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("demo", "One full pick cycle on the built-in simulated camera");
    cmd.parser->add_option("--out", opt->out, "Output folder")->capture_default_str();
    cmd.parser->add_option("--seed", opt->seed, "Scene seed")->capture_default_str();
    cmd.parser->add_option("--parts", opt->parts, "Parts dropped into the scene")
        ->check(CLI::Range(1, 60))
        ->capture_default_str();
    cmd.parser->add_option("--address", opt->address, "Loopback address of the simulated camera")
        ->capture_default_str();
    cmd.run = [opt]() -> int {
        const auto t_start = Clock::now();
        const fs::path out(opt->out);
        const CellConfig config;  // the defaults of config/cell.yaml
        const SegmentationParams seg = segmentationParams(config);
        const sim::PartLibrary library = sim::PartLibrary::standard();
        const sim::SensorParams sensor;

        // 1. The cell before the first scan: plate and templates.
        auto t = Clock::now();
        const PlateFit plate = simulatedPlate(sensor, config.plate, opt->seed);
        if (!plate.ok) throw Error("demo: plate calibration failed: " + plate.message);
        const TemplateDatabase db = simulatorTemplates((out / "templates").string(), library,
                                                       sensor, plate.model, seg, opt->seed);
        const double setup_ms = msSince(t);

        // 2. A bin scene and its ground truth.
        t = Clock::now();
        sim::DropParams drop;
        drop.parts = opt->parts;
        const sim::SceneResult scene = sim::generateScene(library, drop, opt->seed);
        if (scene.scene.parts.empty())
            throw Error("demo: scene generation failed: " + scene.message);
        const sim::RenderResult truth_scan = sim::render(scene.scene, library, sensor, opt->seed);
        if (!truth_scan.ok) throw Error("demo: rendering failed: " + truth_scan.message);
        const double sim_ms = msSince(t);

        // 3. The scan, over GigE Vision: camera served on loopback, ProfileCamera client.
        const SimulatedScan sim_scan =
            scanSimulated(truth_scan.recording, sensor, config.acquisition, opt->address);
        const ScanResult& scan = sim_scan.scan;
        if (!scan.ok()) throw Error("demo: scan failed: " + scan.message);
        const double acquire_ms = sim_scan.ms;
        saveRecording(scan.recording, (out / "recording").string());
        sim::saveTruth(truth_scan.truth, (out / "recording").string());

        // 4. The pick cycle.
        const RangeMap& map = scan.map;  // built block by block as the scan arrived
        CycleOutcome cycle =
            runPickCycle(map, modelsFrom(db, plate.model), config, sim_scan.source);
        cycle.report.stage_ms["acquire"] = acquire_ms;
        if (!cycle.ok) throw Error("demo: cycle failed: " + cycle.message);
        writeCycleOutputs(cycle, map, config.outputs, out.string());

        // 5. The picks against the ground truth.
        const sim::GroundTruth& truth = truth_scan.truth;
        std::printf("pickcell demo: %zu parts dropped (seed %llu), %zu templates of %zu parts\n",
                    scene.scene.parts.size(), static_cast<unsigned long long>(opt->seed),
                    db.entries().size(), library.names().size());
        std::printf(
            "scan over GigE Vision: %d x %d, %d blocks, complete after %d attempt(s) "
            "(%d incomplete buffers re-requested), %.0f ms\n",
            map.cols(), map.rows(), scan.stats.blocks, scan.stats.attempts,
            scan.stats.incomplete_buffers, acquire_ms);
        std::printf("segmentation: %d clusters, %d selected, %d occluded\n\n",
                    cycle.segmentation.counts.clusters, cycle.segmentation.counts.selected,
                    cycle.segmentation.counts.occluded);
        std::cout << pickTable(cycle) << "\n";
        std::printf("%3s %-12s %-12s %-9s %10s %10s\n", "id", "picked as", "truth", "pickable",
                    "err mm", "err deg");
        int wrong = 0;
        for (const JudgedPick& c : judgePicks(cycle, truth, EvaluationParams{})) {
            wrong += c.false_reason.empty() ? 0 : 1;
            if (!c.has_error) {
                std::printf("%3d %-12s %-12s %-9s %10s %10s  <- false pick (%s)\n", c.pick_id,
                            c.picked_as.c_str(), c.truth.c_str(), c.pickable ? "yes" : "NO", "-",
                            "-", c.false_reason.c_str());
                continue;
            }
            std::printf(
                "%3d %-12s %-12s %-9s %10.3f %10.3f%s\n", c.pick_id, c.picked_as.c_str(),
                c.truth.c_str(), c.pickable ? "yes" : "NO", c.error_mm, c.error_deg,
                c.false_reason.empty() ? "" : ("  <- false pick (" + c.false_reason + ")").c_str());
        }
        int pickable = 0;
        for (const sim::PartTruth& gt : truth.parts) pickable += gt.pickable ? 1 : 0;
        std::printf("\n%zu picks, %d false; %d of %zu parts were pickable\n",
                    cycle.report.picks.size(), wrong, pickable, truth.parts.size());
        std::printf(
            "time: set-up %.0f ms, simulation %.0f ms, acquisition %.0f ms, "
            "segmentation %.1f ms, matching %.1f ms, total %.0f ms\n",
            setup_ms, sim_ms, acquire_ms, cycle.segmentation.ms.total,
            cycle.matching.seconds * 1000.0, msSince(t_start));
        std::printf(
            "wrote %s/ (result.json, overlay.png, clusters.ply, disparity-*.png, "
            "recording/, templates/)\n",
            out.string().c_str());
        return wrong == 0 ? kExitOk : kExitFailure;
    };
    return cmd;
}

}  // namespace pickcell
