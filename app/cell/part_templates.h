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
    // Single-part drops to find the resting faces: 64, so that a face seen in
    // a tenth of them (an upright knob, 11 of 64) is found at all.
    int drops = 64;
    // "Up" directions (part frame) closer than this, after any symmetry of
    // the part, are one face: a knob on its side rolled by any angle, a box
    // upside down. Without the symmetries one face split into several and
    // crowded real faces out (16 drops: four "faces" of a knob on its side,
    // no upright knob).
    double same_face_deg = 20.0;
    int max_faces = 8;  // most frequent faces kept
    // A face seen in fewer drops than this share is dropped; a face on which
    // the part can roll (a continuous symmetry axis within same_face_deg of
    // horizontal: a disc or washer on its rim) needs min_rolling_face_share.
    // Rolling rests are marginal (the part leans or rolls on until it stops)
    // and their templates are strips that pieces of other parts fit: with
    // them at 3 %, knob pieces were taken for discs on their rim.
    double min_face_share = 0.03;
    double min_rolling_face_share = 0.1;
    // Scans per face, the rest turned about the vertical by 360 / n degrees
    // (n = this divided by the order of a vertical symmetry; one scan if it is
    // continuous). A tall part's self-shadow falls on a different side of it
    // at each yaw, and a template scanned at one yaw matches the part at
    // another poorly (a knob on its side: OF 50-58 % at some yaws).
    // `eval --scenes 100 --seed 1`, with the faces above, 1 -> 4 scans:
    // see docs/evaluation.md ("Templates of simulated parts").
    int yaws_per_face = 4;
};

struct PartTemplate {
    TemplateEntry entry;  // ready for TemplateDatabase::add; tmpl.T_template_model = rest pose
    int drops_on_face = 0;
};

struct PartTemplatesResult {
    bool ok = false;
    std::string message = "partTemplates was not called";
    std::vector<PartTemplate> templates;  // most frequent face first
};

// One template per stable face of `part` (a PartLibrary part or a loaded mesh).
// The template's points are in the global frame at the resting pose, so the
// entry's tmpl.T_template_model is that pose and T_world_template * T_template_model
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
