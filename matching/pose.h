#pragma once
// Pose conventions of the matcher's output.
#include <Eigen/Geometry>

#include "templates/template.h"

namespace pickcell {

// Roll, pitch, yaw in radians with R = Rz(yaw) * Ry(pitch) * Rx(roll)
// (Z-Y-X, rotations about the fixed world axes x, then y, then z).
// pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi].
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R);
Eigen::Matrix3d fromRollPitchYaw(double roll, double pitch, double yaw);

// The canonical member of a symmetric part's pose class: T * S(phi), S a
// rotation about the symmetry axis (template frame) by one of its symmetries,
// chosen to minimise the rotation angle of T * S (max trace). cN: phi = 2 pi k/N;
// continuous: phi in closed form (trace(R Ra(phi)) = A + B cos phi + C sin phi).
Eigen::Isometry3d canonicalPose(const Eigen::Isometry3d& T_world_part, const Symmetry& symmetry);

}  // namespace pickcell
