#include "app/cell/sim_bin.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "app/cell/truth_check.h"
#include "core/error.h"
#include "sim/render.h"
#include "simcam/serve.h"

namespace pickcell {
namespace {

// Render seed of the n-th scan: the sensor's noise differs scan to scan, as
// a real camera's does, yet every run of a seed is the same.
uint64_t renderSeed(uint64_t seed, int n) {
    return seed ^ (0x9E3779B97F4A7C15ull * static_cast<uint64_t>(n));
}

}  // namespace

SimCameraParams simCameraFor(const Recording& rec, const sim::SensorParams& sensor,
                             const std::string& address, const std::string& serial) {
    SimCameraParams p;
    p.address = address;
    p.serial = serial;
    p.encoder_resolution_mm = sensor.encoder_mm_per_tick;
    return simCameraParamsFor(rec, p);
}

AcquisitionParams acquisitionFor(const Recording& rec, AcquisitionParams base,
                                 const std::string& address) {
    base.address = address;
    base.roi_width = rec.cols;
    base.profiles_per_scan = rec.rows;
    base.profile_rate_hz = 20000.0;
    base.exposure_us = 40.0;
    return base;
}

SimulatedScan scanSimulated(const Recording& recording, const sim::SensorParams& sensor,
                            const AcquisitionParams& base, const std::string& address) {
    const auto t0 = std::chrono::steady_clock::now();
    const SimCameraParams cam_params =
        simCameraFor(recording, sensor, address, SimCameraParams{}.serial);
    SimCameraServer server(cam_params, recordingSource({recording}));
    ProfileCamera camera(acquisitionFor(recording, base, address));
    const CameraStatus status = camera.open();
    if (!status.ok()) throw Error("camera: " + status.message);
    SimulatedScan out;
    out.scan = camera.grabScan();
    camera.close();
    out.source = "gige://" + address + " " + cam_params.serial;
    out.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

SimBin::SimBin(const SimBinParams& params, const AcquisitionParams& base)
    : params_(params), library_(sim::PartLibrary::standard()) {
    drop_.parts = params.parts;
    const sim::SceneResult made = sim::generateScene(library_, drop_, params.seed);
    if (made.scene.parts.empty() && params.parts > 0) {
        throw Error("simulated bin: scene generation failed: " + made.message);
    }
    scene_ = made.scene;
    const std::string error = update();
    if (!error.empty()) throw Error("simulated bin: " + error);
    acquisition_ = acquisitionFor(served_, base, params.address);
    // The camera asks for each scan when it starts (no prefetch), so it always
    // sends the bin as it is now: scan() re-renders before it triggers.
    SimCameraParams camera = simCameraFor(served_, sensor_, params.address, params.serial);
    camera.prefetch = false;
    camera_ = std::make_unique<SimCameraServer>(camera, [this]() -> std::optional<Recording> {
        std::lock_guard<std::mutex> lock(mutex_);
        spdlog::debug("simulated bin: the camera takes render {}", renders_);
        return served_;
    });
    spdlog::info("simulated bin: {} parts (seed {}), camera {} {}", scene_.parts.size(),
                 params.seed, params.address, params.serial);
}

SimBin::~SimBin() = default;

std::string SimBin::update() {
    sim::Scene scene;
    std::set<int> taken;
    int n = 0;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        scene = scene_;
        taken = taken_;
        n = renders_;
    }
    // Highest index first: removing a part shifts the indices above it.
    for (auto it = taken.rbegin(); it != taken.rend(); ++it) {
        const sim::SceneResult rest = sim::removePart(scene, *it, library_, drop_);
        // Every other part is still there or fell off the plate; anything else
        // is a failed simulation, never an emptied bin.
        if (rest.scene.parts.size() + rest.lost_parts + 1 != scene.parts.size()) {
            return "removing part " + std::to_string(*it) + " failed: " + rest.message;
        }
        if (!rest.settled) spdlog::warn("simulated bin: {}", rest.message);
        if (rest.lost_parts > 0) {
            spdlog::info("simulated bin: {} parts fell off the plate", rest.lost_parts);
        }
        scene = rest.scene;
    }
    sim::RenderResult scan = sim::render(scene, library_, sensor_, renderSeed(params_.seed, n));
    if (!scan.ok) return "rendering failed: " + scan.message;
    std::lock_guard<std::mutex> lock(mutex_);
    scene_ = std::move(scene);
    taken_.clear();  // no PICKED meanwhile: the server refuses it during a cycle
    served_ = std::move(scan.recording);
    truth_ = std::move(scan.truth);
    ++renders_;
    return "";
}

Acquisition SimBin::scan(ProfileCamera& camera) {
    bool changed = false;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        changed = !taken_.empty();
    }
    if (changed) {
        const std::string error = update();
        if (!error.empty()) {
            Acquisition a;
            a.message = "simulated bin: " + error;
            return a;
        }
    }
    sim::GroundTruth truth;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        truth = truth_;
        spdlog::debug("simulated bin: scanning render {}", renders_);
    }
    Acquisition a = acquireScan(camera);
    if (!a.ok) return a;
    std::lock_guard<std::mutex> lock(mutex_);
    scanned_truth_ = truth;
    a.truth = std::move(truth);
    return a;
}

std::string SimBin::take(const CellIndices& cells) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (scanned_truth_.labels.empty()) return "no scan of the simulated bin yet";
    const int part = majorityPart(scanned_truth_, cells);
    if (part < 0) return "no simulated part under the pick: nothing was removed";
    taken_.insert(part);
    spdlog::info("simulated bin: part {} ({}) taken", part,
                 scanned_truth_.parts[static_cast<std::size_t>(part)].name);
    return "";
}

int SimBin::partsLeft() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(scene_.parts.size()) - static_cast<int>(taken_.size());
}

}  // namespace pickcell
