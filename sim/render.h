#pragma once
// Rendering a scene through the simulated sensor (sensor.h) into a
// Recording and its ground truth.
#include <string>

#include "core/recording.h"
#include "sim/parts.h"
#include "sim/scene.h"
#include "sim/sensor.h"
#include "sim/truth.h"

namespace pickcell::sim {

struct RenderResult {
    bool ok = false;
    std::string message = "render was not called";
    pickcell::Recording recording;
    GroundTruth truth;
};

// Ray casts every (profile, column) with Embree in a TBB loop over profiles,
// then applies the imperfections of p. Every random draw is a hash of (seed,
// row, column, purpose), so the output is byte-identical for a seed whatever
// the thread count. Fails (ok = false) on invalid params or a part name the
// library does not hold.
RenderResult render(const Scene& scene, const PartLibrary& library, const SensorParams& p,
                    uint64_t seed);

}  // namespace pickcell::sim
