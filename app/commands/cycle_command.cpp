// `pickcell cycle`: one pick cycle from a camera or a recording.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "acquisition/profile_camera.h"
#include "app/cell/cell_calibration.h"
#include "app/cell/cell_session.h"
#include "app/cell/pick_cycle.h"
#include "app/commands/cell_files.h"
#include "app/commands/command.h"
#include "app/server/cycle_history.h"
#include "core/cloud_io.h"
#include "core/error.h"

namespace pickcell {

Command addCycleCommand(CLI::App& app) {
    struct Options {
        CellFiles files;
        std::string camera, replay, out, unit = "mm";
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("cycle", "Run one pick cycle: acquire, segment, match, rank");
    addCellFileOptions(*cmd.parser, opt->files);
    auto* camera = cmd.parser->add_option("--camera", opt->camera, "Scan from this camera address");
    auto* replay = cmd.parser->add_option(
        "--replay", opt->replay, "Use this recording folder, organised PCD or SICK JSON instead");
    camera->excludes(replay);
    cmd.parser->add_option("--unit", opt->unit, "Length unit of a replayed PCD")
        ->check(CLI::IsMember({"mm", "m"}));
    cmd.parser->add_option("--out", opt->out, "Result folder (default outputs.dir)");
    cmd.run = [opt]() -> int {
        const CellConfig config = loadConfigOrDefaults(opt->files.config);
        const CellModels models = loadCellModels(opt->files, config);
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
            ProfileCamera cam(acq);
            Acquisition scan = acquireScan(cam);
            if (!scan.ok) throw Error(scan.message);
            acquire_ms = scan.ms;
            map = std::move(scan.map);
            source = scan.source;
        }
        map = calibratedMap(map, models.sensor);
        CycleOutcome cycle = runPickCycle(map, models, config, source);
        if (acquire_ms > 0) cycle.report.stage_ms["acquire"] = acquire_ms;
        std::filesystem::create_directories(out);
        CycleHistory history((std::filesystem::path(out) / "cycles.sqlite").string());
        appendCycle(history, cycle.report);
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
