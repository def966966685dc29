#pragma once
// The cell between cycles: where scans come from, where results go, which
// picks the robot took. Shared by `cycle` (one cycle) and `serve` (the cell
// server's cycle and PICKED functions).
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "acquisition/profile_camera.h"
#include "app/cell/pick_cycle.h"
#include "app/server/cycle_history.h"
#include "core/recording.h"
#include "sim/truth.h"

namespace pickcell {

// One scan for a cycle.
struct Acquisition {
    bool ok = false;  // starts pessimistic
    std::string message = "not acquired";
    Recording recording;                    // complete when ok
    RangeMap map;                           // its calibrated map (with any column correction)
    std::string source;                     // "gige://<address> <serial>"
    double ms = 0.0;                        // open (if needed) + scan
    std::optional<sim::GroundTruth> truth;  // simulated scans only
};

// One scan from `camera`, opening it first if it is not open. A failed open or
// scan closes the camera, so the next call reconnects: a camera that was lost
// is found again once it answers (ProfileCamera::open reconnects).
Acquisition acquireScan(ProfileCamera& camera);

// Numbers the cycle after the last one in `history` and appends it.
void appendCycle(CycleHistory& history, CycleReport& report);

struct SessionParams {
    std::string out_dir = "pickcell-out";  // cycles.sqlite and one folder per cycle
    bool save_recordings = false;          // recording/ (and truth) in each cycle folder
};

class CellSession {
  public:
    using AcquireFn = std::function<Acquisition()>;
    // The robot took the part these cells show (a simulated bin removes it);
    // returns an error message, empty on success.
    using TakenFn = std::function<std::string(const CellIndices&)>;

    // Opens (creates) out_dir/cycles.sqlite; throws FileError.
    CellSession(CellConfig config, CellModels models, SessionParams params, AcquireFn acquire,
                TakenFn taken = {});

    // One cycle: acquire, pick cycle, history, outputs in out_dir/cycle-NNNN/.
    // Every cycle, failed ones included, is in the history; a failed cycle has
    // no folder unless its scan is saved. Throws FileError if outputs cannot
    // be written. For CellServer's worker thread.
    CycleReport runCycle();

    // CellServer's PICKED: pick `pick.id` of the last cycle was taken.
    std::string picked(const RobotPick& pick);

    // The folder of cycle n.
    std::string cycleDir(int n) const;

  private:
    CellConfig config_;
    CellModels models_;
    SessionParams params_;
    AcquireFn acquire_;
    TakenFn taken_;
    CycleHistory history_;
    std::mutex mutex_;                       // last_picks_: worker writes, I/O thread reads
    std::map<int, CellIndices> last_picks_;  // pick id -> cluster cells of the last cycle
};

}  // namespace pickcell
