#pragma once
// A cell set up as an integrator does it, by the commands: the plate model from
// a scan of the empty plate, and one template ("thing") taught from a scan of
// one part (cli_test walks through the same steps and checks each).
#include <string>

#include "tests/run_pickcell.h"

namespace pickcell::testing {

// Writes dir/plate.yaml and dir/db/. Returns "" or the failing command with
// its output.
inline std::string teachCell(const std::string& dir) {
    const std::string steps[] = {
        "sim render --parts 0 --seed 1 --out " + dir + "/empty",
        "calibrate plate --scan " + dir + "/empty --out " + dir + "/plate.yaml",
        "sim render --parts 1 --placement separated --seed 2 --out " + dir + "/one",
        "template add --db " + dir + "/db --part thing --from " + dir + "/one --plate " + dir +
            "/plate.yaml",
    };
    for (const std::string& step : steps) {
        const PickcellRun r = runPickcell(step);
        if (r.exit_code != 0) return step + "\n" + r.output;
    }
    return "";
}

}  // namespace pickcell::testing
