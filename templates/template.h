#pragma once
// A template: one stable view of one part, as the matcher consumes it
// (method.md §4). Taught in the global frame GR with R = I, t = 0, so the
// template frame is GR at teaching time and a match's pose T_world_part maps
// template points into the scene: p_scene = T_world_part * p_template.
//
// A plain data type: the template database (files, authoring) lives elsewhere.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/range_map.h"

namespace pickcell {

// Rotational symmetry of the part about an axis through `point` (template frame).
struct Symmetry {
    enum class Kind { kNone, kCyclic, kContinuous };
    Kind kind = Kind::kNone;
    int order = 1;                                    // N of cN (kCyclic only)
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit direction, template frame
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // a point on the axis, mm
};

// Parses "none", "cN:axis" (e.g. "c2:z", "c4:x") or "continuous:axis" with axis
// one of x, y, z; the axis passes through `point`. Returns nullopt on bad text.
std::optional<Symmetry> parseSymmetry(const std::string& text,
                                      const Eigen::Vector3d& point = Eigen::Vector3d::Zero());
std::string toString(const Symmetry& s);

struct Template {
    std::string part;  // part name, e.g. "bracket"
    int id = 0;        // template id, unique in the database
    // The organised cut of the teaching scan (template frame, mm). May be empty
    // if only `points` are known (e.g. an imported, unorganised model).
    RangeMap map;
    // Extra or alternative points (template frame, mm). The matcher uses the
    // union of map's valid cells and these.
    std::vector<Eigen::Vector3f> points;
    // The part's full silhouette seen straight down, one point per grid cell
    // it covers with its highest z there (template frame, mm), flanks and
    // self-shadowed faces included: known for templates made from a model,
    // empty for taught scans. The matcher looks for cover over it, so a
    // neighbour leaning over a flank the scan never saw is still found.
    std::vector<Eigen::Vector3f> silhouette;
    // The rest of the model's surface (template frame, mm): samples of its
    // flanks and underside, less the top the silhouette holds. Known for
    // templates made from a model, else empty. The silhouette is the top
    // *in this rest*; a part tipped off it reaches out past that top with
    // its lower body, and the matcher takes the outline from both
    // (matching/cover_check.h, outlineTop).
    std::vector<Eigen::Vector3f> body;
    Symmetry symmetry;
    // Pose of the part's model frame (CAD) in the template frame, for
    // templates made from a model (those with a silhouette: all of a part's
    // then share the model frame); identity for taught scans, whose frame is
    // the model's.
    Eigen::Isometry3d T_template_model = Eigen::Isometry3d::Identity();
    std::vector<Eigen::Isometry3d> grasps;  // T_part_grasp, template frame, mm
    // Per-template overrides of MatchingParams' thresholds.
    std::optional<double> min_overlap_percent;
    std::optional<double> max_error_mm;
};

// Every point of the template: valid cells of map, then points.
std::vector<Eigen::Vector3f> templatePoints(const Template& t);

}  // namespace pickcell
