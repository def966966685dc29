// `pickcell sim ...`: the simulated cell. `sim render` drops parts (or loads a
// scene), renders one scan through the simulated profile camera and writes
// the recording, its ground truth and the scene. `sim serve` (GigE Vision)
// is added beside it as another subcommand of `sim`.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands/command.h"
#include "core/error.h"
#include "core/recording.h"
#include "sim/physics.h"
#include "sim/render.h"
#include "simcam/serve.h"

namespace pickcell {
namespace {

// A false-colour height image for eyes: z from 0 (dark) to z_top (bright),
// missing cells black.
void writePreview(const Recording& rec, double z_top_mm, const std::string& path) {
    cv::Mat grey(rec.rows, rec.cols, CV_8UC1, cv::Scalar(0));
    cv::Mat missing(rec.rows, rec.cols, CV_8UC1, cv::Scalar(0));
    for (int r = 0; r < rec.rows; ++r) {
        for (int c = 0; c < rec.cols; ++c) {
            const uint16_t v = rec.raw[static_cast<std::size_t>(r) * rec.cols + c];
            if (v == rec.missing_value) {
                missing.at<uint8_t>(r, c) = 255;
                continue;
            }
            const double z = rec.sensor_to_world.z.apply(v);
            grey.at<uint8_t>(r, c) =
                static_cast<uint8_t>(std::clamp(20.0 + 235.0 * z / z_top_mm, 0.0, 255.0));
        }
    }
    cv::Mat colour;
    cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
    colour.setTo(cv::Scalar(0, 0, 0), missing);
    if (!cv::imwrite(path, colour)) throw FileError(path, "cannot write the preview image");
}

struct RenderOptions {
    uint64_t seed = 1;
    int parts = 12;
    std::string scene_file;
    std::string out = "sim-out";
    std::string placement = "pile";
    bool bin = false;
    bool ideal = false;
    bool preview = false;
    int profiles = 0;
    int columns = 0;
};

int runRender(const RenderOptions& o) {
    namespace fs = std::filesystem;
    sim::PartLibrary library = sim::PartLibrary::standard();
    sim::Scene scene;
    if (!o.scene_file.empty()) {
        scene = sim::loadScene(o.scene_file);
        for (const auto& [name, path] : scene.mesh_files) library.add(sim::loadPart(name, path));
    } else {
        sim::DropParams drop;
        drop.parts = o.parts;
        drop.placement = o.placement;
        drop.bin = o.bin;
        const sim::SceneResult made = sim::generateScene(library, drop, o.seed);
        if (made.scene.parts.empty() && o.parts > 0) {
            spdlog::error("sim render: {}", made.message);
            return kExitFailure;
        }
        if (!made.settled) spdlog::warn("sim render: {}", made.message);
        spdlog::info("scene: {}", made.message);
        scene = made.scene;
    }
    sim::SensorParams sensor = o.ideal ? sim::idealSensor() : sim::SensorParams{};
    if (o.profiles > 0) sensor.profiles = o.profiles;
    if (o.columns > 0) sensor.columns = o.columns;
    const sim::RenderResult out = sim::render(scene, library, sensor, o.seed);
    if (!out.ok) {
        spdlog::error("sim render: {}", out.message);
        return kExitUsage;
    }
    saveRecording(out.recording, o.out);
    sim::saveTruth(out.truth, o.out);
    sim::saveScene(scene, (fs::path(o.out) / "scene.yaml").string());
    if (o.preview) writePreview(out.recording, 40.0, (fs::path(o.out) / "preview.png").string());
    int pickable = 0;
    for (const auto& p : out.truth.parts) pickable += p.pickable;
    std::cout << "pickcell sim render: " << out.message << "\n"
              << "  parts      " << scene.parts.size() << " (" << pickable << " pickable)\n"
              << "  recording  " << o.out << " (recording.yaml, range.png)\n"
              << "  truth      " << (fs::path(o.out) / "truth.yaml").string() << ", labels.png\n"
              << "  scene      " << (fs::path(o.out) / "scene.yaml").string() << "\n";
    return kExitOk;
}

struct ServeOptions {
    RenderOptions scene;                  // what to render when no recording is given
    std::vector<std::string> recordings;  // serve these instead, in turn
    std::string address = "127.0.0.1";
    std::string serial = "SIM0001";
};

// `sim serve`: the simulated camera as a GigE Vision device until SIGTERM.
int runServe(const ServeOptions& o) {
    // Block the stop signals before any thread exists (rendering starts TBB
    // workers), so SIGTERM reaches serveUntilSignal's wait and nothing else.
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGINT);
    pthread_sigmask(SIG_BLOCK, &stop, nullptr);

    std::vector<Recording> scans;
    for (const std::string& dir : o.recordings) scans.push_back(loadRecording(dir));
    if (scans.empty()) {
        sim::PartLibrary library = sim::PartLibrary::standard();
        sim::Scene scene;
        if (!o.scene.scene_file.empty()) {
            scene = sim::loadScene(o.scene.scene_file);
            for (const auto& [name, path] : scene.mesh_files)
                library.add(sim::loadPart(name, path));
        } else {
            sim::DropParams drop;
            drop.parts = o.scene.parts;
            scene = sim::generateScene(library, drop, o.scene.seed).scene;
        }
        const sim::RenderResult r = sim::render(scene, library, sim::SensorParams{}, o.scene.seed);
        if (!r.ok) {
            spdlog::error("sim serve: {}", r.message);
            return kExitFailure;
        }
        scans.push_back(r.recording);
    }
    SimCameraParams params;
    params.address = o.address;
    params.serial = o.serial;
    params.encoder_resolution_mm = sim::SensorParams{}.encoder_mm_per_tick;
    params = simCameraParamsFor(scans.front(), params);
    const int served = serveUntilSignal(params, recordingSource(std::move(scans)), std::cout);
    spdlog::info("sim serve: stopped after {} scans", served);
    return kExitOk;
}

}  // namespace

Command addSimCommand(CLI::App& app) {
    Command cmd;
    cmd.parser =
        app.add_subcommand("sim", "Simulated profile camera: render scenes, serve GigE Vision");
    cmd.parser->require_subcommand(1);
    auto opt = std::make_shared<RenderOptions>();
    CLI::App* render = cmd.parser->add_subcommand(
        "render", "Drop parts (or load a scene), render one scan, write recording + truth + scene");
    render->add_option("--seed", opt->seed, "Seed of the scene and of the sensor noise")
        ->capture_default_str();
    render->add_option("--parts", opt->parts, "Parts to drop")->capture_default_str();
    render->add_option("--scene", opt->scene_file, "Render this scene.yaml instead of dropping")
        ->check(CLI::ExistingFile);
    render->add_option("--out", opt->out, "Output folder")->capture_default_str();
    render->add_option("--placement", opt->placement, "pile | separated")
        ->check(CLI::IsMember({"pile", "separated"}))
        ->capture_default_str();
    render->add_flag("--bin", opt->bin, "Drop into a bin with walls");
    render->add_flag("--ideal", opt->ideal, "No noise, mixed points, outliers, texture or ramp");
    render->add_flag("--preview", opt->preview, "Also write preview.png (false-colour heights)");
    render->add_option("--profiles", opt->profiles, "Profiles per scan (default 1280)");
    render->add_option("--columns", opt->columns, "Columns per profile (default 1280)");
    auto serve_opt = std::make_shared<ServeOptions>();
    CLI::App* serve = cmd.parser->add_subcommand(
        "serve", "Serve a simulated scene (or recordings) as a GigE Vision profile camera");
    serve->add_option("--seed", serve_opt->scene.seed, "Seed of the dropped scene")
        ->capture_default_str();
    serve->add_option("--parts", serve_opt->scene.parts, "Parts to drop")->capture_default_str();
    serve->add_option("--scene", serve_opt->scene.scene_file, "Serve this scene.yaml")
        ->check(CLI::ExistingFile);
    serve->add_option("--recording", serve_opt->recordings, "Serve these recordings in turn")
        ->check(CLI::ExistingDirectory);
    serve->add_option("--address", serve_opt->address, "Loopback address to serve on")
        ->capture_default_str();
    serve->add_option("--serial", serve_opt->serial, "Device serial number (<= 15 chars)")
        ->capture_default_str();
    cmd.run = [opt, render, serve, serve_opt]() -> int {
        if (render->parsed()) return runRender(*opt);
        if (serve->parsed()) return runServe(*serve_opt);
        return kExitUsage;
    };
    return cmd;
}

}  // namespace pickcell
