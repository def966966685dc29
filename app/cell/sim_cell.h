#pragma once
// The simulated cell: what `demo` and `eval` need to run the real pipeline on
// the simulator's scenes — templates of the simulator's parts, and a scan of
// a simulated recording through the real GigE Vision path.
#include <string>

#include "acquisition/acquisition_params.h"
#include "acquisition/profile_camera.h"
#include "segmentation/segment.h"
#include "sim/parts.h"
#include "sim/sensor.h"
#include "templates/template_db.h"

namespace pickcell {

// The template database of the library's parts: loaded if `dir` holds one,
// otherwise authored from the part models (as `template from-mesh` does) and
// stored there. Throws Error if a part yields no template.
TemplateDatabase simulatorTemplates(const std::string& dir, const sim::PartLibrary& library,
                                    const sim::SensorParams& sensor, const PlateModel& plate,
                                    const SegmentationParams& seg, uint64_t seed);

struct SimulatedScan {
    ScanResult scan;     // its status says whether the scan is complete
    std::string source;  // "gige://ADDRESS SERIAL"
    double ms = 0.0;     // wall time of open + grab + close
};

// Serves `recording` as a GigE Vision profile camera on `address` (loopback),
// and scans it with ProfileCamera configured from `acquisition` (address, ROI
// and scan length are set to the recording's). Throws Error if the camera
// cannot be served or opened.
SimulatedScan scanSimulated(const Recording& recording, const sim::SensorParams& sensor,
                            AcquisitionParams acquisition, const std::string& address);

}  // namespace pickcell
