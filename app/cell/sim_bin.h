#pragma once
// A simulated bin behind a real GigE Vision camera: the cell's view of the
// paper's iterations without hardware. A seeded pile is rendered and served
// in-process as a profile camera on loopback; when the robot reports a pick,
// that part is taken out of the scene, the rest settle (Bullet), and the next
// scan shows the bin as it is now, so parts that were covered become pickable.
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "acquisition/acquisition_params.h"
#include "app/cell/cell_session.h"
#include "sim/parts.h"
#include "sim/physics.h"
#include "sim/scene.h"
#include "sim/sensor.h"
#include "simcam/sim_camera_server.h"

namespace pickcell {

// The simulated camera that serves recordings like `rec` (its width, Scan3d
// axes, missing value; the sensor's encoder resolution) on `address`.
SimCameraParams simCameraFor(const Recording& rec, const sim::SensorParams& sensor,
                             const std::string& address, const std::string& serial);

// Acquisition settings that scan `rec` whole from that camera at a profile rate
// the loopback stream carries without loss (docs gige.md).
AcquisitionParams acquisitionFor(const Recording& rec, AcquisitionParams base,
                                 const std::string& address);

struct SimulatedScan {
    ScanResult scan;     // its status says whether the scan is complete
    std::string source;  // "gige://ADDRESS SERIAL"
    double ms = 0.0;     // wall time of open + grab + close
};

// One scan of `recording` through the real GigE Vision path: served as a
// profile camera on `address` (loopback) for this call only, scanned by
// ProfileCamera set up by acquisitionFor(). Throws Error if the camera cannot
// be served or opened.
SimulatedScan scanSimulated(const Recording& recording, const sim::SensorParams& sensor,
                            const AcquisitionParams& base, const std::string& address);

struct SimBinParams {
    uint64_t seed = 1;                  // scene and sensor noise
    int parts = 6;                      // parts dropped into the bin
    std::string address = "127.0.0.1";  // loopback address of the simulated camera
    std::string serial = "SIMBIN";
};

class SimBin {
  public:
    // Drops the parts, renders the first scan and starts serving it. Throws
    // Error if the scene, the render or the camera fails.
    SimBin(const SimBinParams& params, const AcquisitionParams& base);
    ~SimBin();
    SimBin(const SimBin&) = delete;
    SimBin& operator=(const SimBin&) = delete;

    // How the cell's ProfileCamera must be set to scan this bin.
    const AcquisitionParams& acquisition() const { return acquisition_; }

    // A cycle's scan: the parts taken since the last scan are removed and the
    // bin re-rendered first; the scan comes through `camera` (GigE Vision) and
    // carries the ground truth of what was served.
    Acquisition scan(ProfileCamera& camera);

    // The robot took the part that `cells` of the last scan show (its majority
    // part): it is removed before the next scan. Error if no part is there.
    std::string take(const CellIndices& cells);

    int partsLeft() const;

    const sim::SensorParams& sensor() const { return sensor_; }
    const sim::PartLibrary& library() const { return library_; }

  private:
    std::string update();  // applies taken_ to scene_, re-renders; error or ""

    SimBinParams params_;
    sim::PartLibrary library_;
    sim::SensorParams sensor_;
    sim::DropParams drop_;
    AcquisitionParams acquisition_;
    mutable std::mutex mutex_;  // everything below: camera thread, worker, I/O thread
    sim::Scene scene_;
    Recording served_;                // what the camera sends for the next scan
    sim::GroundTruth truth_;          // of served_
    sim::GroundTruth scanned_truth_;  // of the last scan handed to a cycle
    std::set<int> taken_;             // part indices of scene_ to remove before the next scan
    int renders_ = 0;
    std::unique_ptr<SimCameraServer> camera_;
};

}  // namespace pickcell
