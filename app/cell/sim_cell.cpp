#include "app/cell/sim_cell.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "app/cell/part_templates.h"
#include "core/error.h"
#include "simcam/serve.h"
#include "simcam/sim_camera_server.h"

namespace pickcell {

TemplateDatabase simulatorTemplates(const std::string& dir, const sim::PartLibrary& library,
                                    const sim::SensorParams& sensor, const PlateModel& plate,
                                    const SegmentationParams& seg, uint64_t seed) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir);
    if (!db.entries().empty()) return db;
    for (const std::string& name : library.names()) {
        const PartTemplatesResult r =
            partTemplates(library.at(name), sensor, plate, seg, FaceSearchParams{}, seed);
        if (!r.ok) throw Error("templates of '" + name + "': " + r.message);
        for (const PartTemplate& t : r.templates) db.add(t.entry);
        spdlog::debug("{}", r.message);
    }
    // What was stored, so a fresh database and a loaded one give the same
    // results bit for bit (the stored model poses are rounded).
    return TemplateDatabase::open(dir);
}

SimulatedScan scanSimulated(const Recording& recording, const sim::SensorParams& sensor,
                            AcquisitionParams acquisition, const std::string& address) {
    const auto t0 = std::chrono::steady_clock::now();
    SimCameraParams cam_params;
    cam_params.address = address;
    cam_params.encoder_resolution_mm = sensor.encoder_mm_per_tick;
    cam_params = simCameraParamsFor(recording, cam_params);
    SimCameraServer server(cam_params, recordingSource({recording}));
    acquisition.address = address;
    acquisition.roi_width = recording.cols;
    acquisition.profiles_per_scan = recording.rows;
    ProfileCamera camera(acquisition);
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

}  // namespace pickcell
