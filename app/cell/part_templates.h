#pragma once
// Templates of a part from its model, without the physical part: the part is
// dropped alone on the simulated plate until its stable resting faces are
// known, each face is scanned with the cell's own sensor model and segmented
// with the cell's own parameters, and the cluster becomes the template, taught
// in the global frame as a real scan would be (method.md §4).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "segmentation/segment.h"
#include "sim/parts.h"
#include "sim/sensor.h"
#include "templates/template_db.h"

namespace pickcell {

struct FaceSearchParams {
    int drops = 16;               // single-part drops to find the resting faces
    double same_face_deg = 20.0;  // "up" directions closer than this are one face
    // Most frequent faces kept. 4, not 3: an L bracket lying on its side (the
    // L seen from above) is its fourth face in single drops but common in a
    // bin; `eval --scenes 100 --seed 1`, 3 -> 4: identification 79.9 ->
    // 82.2 %, picks 414 -> 430, false picks the same 5 (held-out seeds
    // 2001-2050: 81.0 -> 83.1 %, 213 -> 221, the same 4). 5 faces with a
    // 5 % share: 83.8 %, but 3 more false picks (knob heads taken for a disc
    // face).
    int max_faces = 4;
    double min_face_share = 0.1;  // a face seen in fewer drops than this share is dropped
};

struct PartTemplate {
    TemplateEntry entry;  // ready for TemplateDatabase::add; T_template_model = rest pose
    int drops_on_face = 0;
};

struct PartTemplatesResult {
    bool ok = false;
    std::string message = "partTemplates was not called";
    std::vector<PartTemplate> templates;  // most frequent face first
};

// One template per stable face of `part` (a PartLibrary part or a loaded mesh).
// The template's points are in the global frame at the resting pose, so the
// entry's T_template_model is that pose and T_world_template * T_template_model
// is the model's pose in a scene.
PartTemplatesResult partTemplates(const sim::PartModel& part, const sim::SensorParams& sensor,
                                  const PlateModel& plate, const SegmentationParams& seg,
                                  const FaceSearchParams& faces, uint64_t seed);

// Symmetry of the template for the matcher: the part's continuous or highest
// order symmetry whose axis is (within 25 deg) vertical at rest.
Symmetry templateSymmetry(const std::vector<sim::Symmetry>& part_symmetries,
                          const Eigen::Isometry3d& T_world_part_rest);

// The organised cut of a cluster: its bounding box of the map, other cells missing.
RangeMap cutCluster(const RangeMap& map, const CellIndices& cells);

// The template database of every part of `library`: loaded if `dir` holds one,
// otherwise authored there from the part models (as `template from-mesh` does).
// Throws Error if a part gives no template. (demo, serve --simulate)
TemplateDatabase simulatorTemplates(const std::string& dir, const sim::PartLibrary& library,
                                    const sim::SensorParams& sensor, const PlateModel& plate,
                                    const SegmentationParams& seg, uint64_t seed);

// An empty-plate scan of the sensor, fitted: what `calibrate plate` does at a
// real cell with an empty plate.
PlateFit simulatedPlate(const sim::SensorParams& sensor, const PlateParams& params, uint64_t seed);

}  // namespace pickcell
