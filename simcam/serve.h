#pragma once
// Running the simulated camera as a process (`pickcell sim serve`, test helpers).
#include <iosfwd>
#include <vector>

#include "simcam/sim_camera_server.h"

namespace pickcell {

// A source serving the recordings in order, then again from the first (a scene that is
// scanned over and over), or only once when `repeat` is false.
ScanSource recordingSource(std::vector<Recording> recordings, bool repeat = true);

// Serves until SIGTERM or SIGINT: prints one line "READY <address> <serial>" to `out`
// once the camera answers, then blocks. Blocks both signals in the calling thread first,
// so call it before starting other threads. Returns the number of scans served; throws
// Error if the camera cannot be served.
int serveUntilSignal(const SimCameraParams& params, ScanSource source, std::ostream& out);

}  // namespace pickcell
