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

}  // namespace pickcell
