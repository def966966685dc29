#pragma once
// The residuals of one ICP round as ONE Ceres residual block with an analytic
// Jacobian (pitfalls.md: ~4x faster than a block per point, ~2x faster than
// dynamic autodiff).
//
// Pose x = (q, t): q a unit quaternion (Eigen order x, y, z, w, on
// ceres::EigenQuaternionManifold), t in mm. A centred template point a_i
// (a_i = p_i - c, c the template centroid) maps to  p_i' = R(q) a_i + t.
// Each correspondence i carries a target point b_i, a unit direction u_i and
// a weight s_i = sqrt(w_i):
//
//     r_i = s_i * u_i^T (R(q) a_i + t - b_i)                          (1)
//
// u_i is the cluster's surface normal at b_i (point-to-plane) or, for a
// template point outside the cluster's footprint, the current direction
// (p_i' - b_i)/|p_i' - b_i|, which makes r_i the point-to-point distance and
// pulls the footprints together. The weights are the robust loss applied as
// iteratively reweighted least squares: Ceres applies a LossFunction to a whole
// block's squared norm, so a per-point loss cannot be a Ceres loss here.
//
// Jacobians. dr/dt = s u^T. For the rotation, a change dq of the unit
// quaternion (dq orthogonal to q) turns the point by the angle vector
// omega = 2 vec(dq * conj(q)) (q' = omega/2 * q), so d(R a) = omega x R a and
//     dr = s u^T (omega x R a) = g^T omega,   g = s (R a) x u,
//     dr/dq = 2 g^T G(q),   G(q) dq = vec(dq * conj(q)) = w dv - dw v + v x dv
// i.e. dr/dv = 2 (w g + g x v)^T, dr/dw = -2 g^T v, q = (v, w).            (2)
// At a unit q, (2) is the derivative of r(q / |q|) (Evaluate normalises q):
// zero along q itself, so the manifold's PlusJacobian passes it on
// unchanged. One cross product per point on top of R a, which (1) needs
// anyway: half the cost of differentiating the unit-quaternion formula term
// by term.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

namespace pickcell {

struct Correspondence {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();   // centred template point, mm
    Eigen::Vector3d b = Eigen::Vector3d::Zero();   // cluster point, mm
    Eigen::Vector3d u = Eigen::Vector3d::UnitZ();  // unit direction of the residual
    double s = 0.0;                                // sqrt of the IRLS weight; 0 = rejected
};

class IcpCost final : public ceres::CostFunction {
  public:
    // Reads `corr` at every evaluation (not owned): the ICP renews it in place
    // between evaluations of one solve (icp.cpp).
    explicit IcpCost(const std::vector<Correspondence>* corr) : corr_(corr) {
        set_num_residuals(static_cast<int>(corr->size()));
        mutable_parameter_block_sizes()->assign({4, 3});
    }

    bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override;

  private:
    const std::vector<Correspondence>* corr_;
};

}  // namespace pickcell
