// `pickcell cycle`: one pick cycle from a camera or a recording.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "acquisition/profile_camera.h"
#include "app/cell/cell_calibration.h"
#include "app/cell/pick_cycle.h"
#include "app/commands/command.h"
#include "app/server/cycle_history.h"
#include "core/cloud_io.h"
#include "core/error.h"

namespace pickcell {

Command addCycleCommand(CLI::App& app) {
    struct Options {
        std::string config, templates, plate, camera, replay, out, unit = "mm";
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("cycle", "Run one pick cycle: acquire, segment, match, rank");
    cmd.parser->add_option("--config", opt->config, "cell.yaml")->check(CLI::ExistingFile);
    cmd.parser->add_option("--templates", opt->templates, "Template database folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd.parser->add_option("--plate", opt->plate, "Plate model (pickcell calibrate plate)")
        ->required()
        ->check(CLI::ExistingFile);
    auto* camera = cmd.parser->add_option("--camera", opt->camera, "Scan from this camera address");
    auto* replay = cmd.parser->add_option(
        "--replay", opt->replay, "Use this recording folder, organised PCD or SICK JSON instead");
    camera->excludes(replay);
    cmd.parser->add_option("--unit", opt->unit, "Length unit of a replayed PCD")
        ->check(CLI::IsMember({"mm", "m"}));
    cmd.parser->add_option("--out", opt->out, "Result folder (default outputs.dir)");
    cmd.run = [opt]() -> int {
        const CellConfig config = opt->config.empty() ? CellConfig{} : loadCellConfig(opt->config);
        const TemplateDatabase db = TemplateDatabase::open(opt->templates);
        CellModels models = modelsFrom(db, loadPlateModel(opt->plate));
        const CellCalibration calibration = cellCalibration(config);
        models.T_robot_world = calibration.T_robot_world;
        models.calibration = calibration.description;
        const std::string out = opt->out.empty() ? config.outputs.dir : opt->out;

        RangeMap map;
        std::string source;
        double acquire_ms = 0.0;
        if (!opt->replay.empty()) {
            map = loadRangeMap(opt->replay, opt->unit == "m" ? 1000.0 : 1.0);
            source = opt->replay;
        } else {
            AcquisitionParams acq = config.acquisition;
            if (!opt->camera.empty()) acq.address = opt->camera;
            const auto t0 = std::chrono::steady_clock::now();
            ProfileCamera cam(acq);
            const CameraStatus status = cam.open();
            if (!status.ok()) throw Error("camera: " + status.message);
            const ScanResult scan = cam.grabScan();
            if (!scan.ok()) throw Error("scan: " + scan.message);
            acquire_ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            map = toRangeMap(scan.recording);
            source = "gige://" + acq.address + " " + cam.identity().serial;
        }
        map = calibratedMap(map, calibration);
        CycleOutcome cycle = runPickCycle(map, models, config, source);
        if (acquire_ms > 0) cycle.report.stage_ms["acquire"] = acquire_ms;
        std::filesystem::create_directories(out);
        CycleHistory history((std::filesystem::path(out) / "cycles.sqlite").string());
        const std::vector<HistoryEntry> previous = history.last(1);
        cycle.report.cycle = previous.empty() ? 1 : previous.front().cycle + 1;
        history.append(cycle.report);
        if (!cycle.ok) {
            spdlog::error("cycle: {}", cycle.message);
            return kExitFailure;
        }
        writeCycleOutputs(cycle, map, config.outputs, out);
        std::cout << "cycle " << cycle.report.cycle << " on " << source << ": " << cycle.message
                  << "\n\n"
                  << pickTable(cycle) << "\nwrote " << out << "/\n";
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
