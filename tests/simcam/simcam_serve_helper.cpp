// Test helper: serves a synthetic scan as a camera process until SIGTERM.
//   simcam_serve_helper [rows] [cols] [serial]
// Prints "READY <address> <serial>" when serving; exit code 0 after a clean stop.
#include <cstdlib>
#include <iostream>
#include <string>

#include "core/error.h"
#include "simcam/serve.h"
#include "tests/acquisition/synthetic_scan.h"

int main(int argc, char** argv) {
    using namespace pickcell;
    test::SyntheticScanSpec spec;
    if (argc > 1) spec.rows = std::atoi(argv[1]);
    if (argc > 2) spec.cols = std::atoi(argv[2]);
    const Recording rec = test::syntheticScan(spec);
    SimCameraParams params = simCameraParamsFor(rec);
    params.encoder_resolution_mm = spec.encoder_resolution_mm;
    params.stage_y_origin_mm = spec.y_origin_mm;
    params.default_line_rate_hz = spec.profile_rate_hz;
    if (argc > 3) params.serial = argv[3];
    try {
        const int scans = serveUntilSignal(params, recordingSource({rec}), std::cout);
        std::cerr << "served " << scans << " scans\n";
    } catch (const Error& e) {
        std::cerr << e.what() << "\n";
        return 1;
    }
    return 0;
}
