#pragma once
// Comparing what the cell decided with what the simulator knows.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/range_map.h"
#include "sim/parts.h"
#include "sim/truth.h"

namespace pickcell {

struct PoseError {
    double translation_mm = 0.0;
    double rotation_deg = 0.0;
};

// Error of an estimated part pose against the true one, up to the part's
// symmetries (generators in the part frame; a continuous one removes the twist
// about its axis: min over phi of angle(Q Rz(phi)) = angle(a, Q a)).
PoseError poseError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_true,
                    const std::vector<sim::Symmetry>& symmetries);

// The part most of the cells came from (sim label), or -1 if most are plate,
// missing or outliers.
int majorityPart(const sim::GroundTruth& truth, const CellIndices& cells);

// One pick judged against the truth: the cluster's majority part must be the
// part picked, nothing may lie over it, and the pose must be within tolerance.
struct PickCheck {
    bool ok = false;  // starts pessimistic
    int part = -1;    // majorityPart of the cluster, -1 if none
    PoseError error;  // against that part's true pose (when part >= 0)
    // Why the pick is false, empty when ok: "no part", "wrong part",
    // "covered part" or "pose error" (docs/evaluation.md).
    std::string reason = "not checked";
    std::string message = "checkPick was not called";
};

struct PickTolerance {
    double translation_mm = 1.0;
    double rotation_deg = 1.0;
};

PickCheck checkPick(const sim::GroundTruth& truth, const CellIndices& cells,
                    const std::string& part_name, const Eigen::Isometry3d& T_world_model,
                    const PickTolerance& tolerance = {});

}  // namespace pickcell
