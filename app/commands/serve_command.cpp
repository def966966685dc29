// `pickcell serve`: the cell server for a robot or PLC (docs/robot-protocol.md).
// Each TRIGGER scans from the camera (or the simulated bin), runs the pick
// cycle, writes the cycle's folder and history, and replies with the picks in
// the robot frame. Stops cleanly on SIGINT or SIGTERM.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cell/cell_calibration.h"
#include "app/cell/cell_session.h"
#include "app/cell/part_templates.h"
#include "app/cell/sim_bin.h"
#include "app/commands/cell_files.h"
#include "app/commands/command.h"
#include "app/server/cell_server.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

struct ServeOptions {
    std::string config, templates, plate, camera, out = "pickcell-out", listen;
    int port = -1;  // -1: robot.port of cell.yaml
    bool record = false;
    bool simulate = false;
    SimBinParams sim;
};

CellServerOptions serverOptions(const RobotParams& robot, const ServeOptions& o) {
    CellServerOptions s;
    s.address = o.listen.empty() ? robot.listen_address : o.listen;
    s.port = o.port >= 0 ? o.port : robot.port;
    s.default_format = robot.reply_format == "csv" ? ReplyFormat::kCsv : ReplyFormat::kJson;
    const std::optional<RotationConvention> rotation = parseRotationConvention(robot.rotation);
    if (!rotation) throw ConfigError("robot.rotation: unknown convention '" + robot.rotation + "'");
    s.rotation = *rotation;
    return s;
}

// Waits for SIGINT or SIGTERM. Both are blocked before any thread starts (so
// every thread inherits the mask and only sigwait takes them).
class StopSignals {
  public:
    StopSignals() {
        sigemptyset(&set_);
        sigaddset(&set_, SIGTERM);
        sigaddset(&set_, SIGINT);
        pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    }
    int wait() {
        int signal_number = 0;
        sigwait(&set_, &signal_number);
        return signal_number;
    }

  private:
    sigset_t set_;
};

int runServe(const ServeOptions& o) {
    StopSignals signals;
    const CellConfig config = loadConfigOrDefaults(o.config);
    const CellServerOptions server_options = serverOptions(config.robot, o);
    if (!o.simulate && (o.templates.empty() || o.plate.empty())) {
        spdlog::error("serve: --templates and --plate are required (or --simulate)");
        return kExitUsage;
    }

    // The camera side: a real camera, or the simulated bin served in-process.
    std::unique_ptr<SimBin> bin;
    AcquisitionParams acq = config.acquisition;
    if (!o.camera.empty()) acq.address = o.camera;
    PlateModel plate;
    if (o.simulate) {
        bin = std::make_unique<SimBin>(o.sim, acq);
        acq = bin->acquisition();
        const PlateFit fit = simulatedPlate(bin->sensor(), config.plate, o.sim.seed);
        if (!fit.ok) throw Error("serve: plate calibration failed: " + fit.message);
        plate = fit.model;
        fs::create_directories(o.out);
        savePlateModel(plate, (fs::path(o.out) / "plate.yaml").string());
    } else {
        plate = loadPlateModel(o.plate);
    }
    const std::string templates_dir =
        o.templates.empty() ? (fs::path(o.out) / "templates").string() : o.templates;
    const TemplateDatabase db =
        o.simulate ? simulatorTemplates(templates_dir, bin->library(), bin->sensor(), plate,
                                        segmentationParams(config), o.sim.seed)
                   : TemplateDatabase::open(templates_dir);
    // Scans corrected and poses in the robot frame as `cycle` gives them.
    CellModels models = modelsFrom(db, plate);
    addCalibration(models, config);

    ProfileCamera camera(acq);
    CellSession::AcquireFn acquire = [&camera, &bin] {
        return bin ? bin->scan(camera) : acquireScan(camera);
    };
    CellSession::TakenFn taken;
    if (bin) taken = [&bin](const CellIndices& cells) { return bin->take(cells); };
    SessionParams session_params;
    session_params.out_dir = o.out;
    session_params.save_recordings = o.record || o.simulate;
    CellSession session(config, std::move(models), session_params, acquire, taken);

    CellServer server(
        server_options, [&session] { return session.runCycle(); },
        [&session](const RobotPick& pick) { return session.picked(pick); });
    server.start();
    spdlog::info("serve: {} templates, camera {}{}, results in {}/", db.entries().size(),
                 acq.address, o.simulate ? " (simulated bin)" : "", o.out);
    // One line for whoever started us (tests, scripts): where the robot connects.
    std::cout << "READY " << server_options.address << ":" << server.port() << std::endl;
    const int signal_number = signals.wait();
    spdlog::info("serve: signal {}, stopping", signal_number);
    server.stop();  // waits for a running cycle, closes every connection
    camera.close();
    return kExitOk;
}

void addServeOptions(CLI::App& serve, ServeOptions& o) {
    serve.add_option("--config", o.config, "cell.yaml")->check(CLI::ExistingFile);
    serve.add_option("--templates", o.templates,
                     "Template database folder (--simulate: default OUT/templates, "
                     "authored from the simulator's parts if empty)");
    serve.add_option("--plate", o.plate, "Plate model (pickcell calibrate plate)")
        ->check(CLI::ExistingFile);
    serve.add_option("--camera", o.camera,
                     "Camera address (default acquisition.address; with --simulate the loopback "
                     "address the simulated camera serves on)");
    serve.add_option("--out", o.out, "Output folder: cycles.sqlite, cycle-NNNN/")
        ->capture_default_str();
    serve.add_option("--listen", o.listen, "Listen address (default robot.listen_address)");
    serve.add_option("--port", o.port, "TCP port, 0 = any free (default robot.port)")
        ->check(CLI::Range(0, 65535));
    serve.add_flag("--record", o.record, "Save every cycle's scan as a recording");
    CLI::Option* simulate =
        serve.add_flag("--simulate", o.simulate,
                       "Serve a simulated bin as the camera; PICKED removes the part from it");
    serve.add_option("--seed", o.sim.seed, "Simulated bin: scene seed")
        ->needs(simulate)
        ->capture_default_str();
    serve.add_option("--parts", o.sim.parts, "Simulated bin: parts dropped")
        ->needs(simulate)
        ->check(CLI::Range(0, 60))
        ->capture_default_str();
}

}  // namespace

Command addServeCommand(CLI::App& app) {
    auto opt = std::make_shared<ServeOptions>();
    CLI::App* serve =
        app.add_subcommand("serve", "Cell server for a robot or PLC (TCP line protocol)");
    addServeOptions(*serve, *opt);
    return {serve, [opt] {
                ServeOptions o = *opt;
                // With --simulate, --camera is where the simulated camera serves.
                if (o.simulate && !o.camera.empty()) o.sim.address = o.camera;
                return runServe(o);
            }};
}

}  // namespace pickcell
