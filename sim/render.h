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

// The part seen straight down, with no sensor: no shadows, no occlusion, no
// noise. For every cell of `grid`'s organisation (x from its GridSpec column,
// y from the row's y_mm) under the posed part, the point (x, y, highest z of
// the mesh there); cells the part does not cover give nothing. This is the
// part's full silhouette with its top surface: what a template needs to see
// what lies over a flank the sensor could not scan (matching/cover_check.h).
std::vector<Eigen::Vector3f> topSilhouette(const PartModel& part,
                                           const Eigen::Isometry3d& T_world_part,
                                           const pickcell::RangeMap& grid);

// The rest of the posed part's surface: samples of every triangle at most
// spacing_mm apart, thinned to one per voxel of half that (every point of a
// face within 1.6 spacings of one), less those within 0.5 mm under the top
// of their cell in `top` (topSilhouette of the same pose and grid), which
// that top already holds. Posed as a template is, tipped off this rest, the part's lower
// body reaches out past its top surface seen from above; these samples are
// that body (matching/cover_check.h, outlineTop).
std::vector<Eigen::Vector3f> surfaceUnderTop(const PartModel& part,
                                             const Eigen::Isometry3d& T_world_part,
                                             const pickcell::RangeMap& grid,
                                             const std::vector<Eigen::Vector3f>& top,
                                             double spacing_mm);

}  // namespace pickcell::sim
