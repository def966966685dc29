#include "matching/icp_cost.h"

#include <Eigen/Geometry>

namespace pickcell {

bool IcpCost::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
    const Eigen::Map<const Eigen::Quaterniond> q(x[0]);
    const Eigen::Map<const Eigen::Vector3d> t(x[1]);
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    const Eigen::Vector3d v = q.vec();
    const double w = q.w();
    const std::vector<Correspondence>& corr = *corr_;
    for (std::size_t i = 0; i < corr.size(); ++i) {
        const Correspondence& c = corr[i];
        residuals[i] = c.s * c.u.dot(R * c.a + t - c.b);  // (1)
        if (!jacobians) continue;
        if (jacobians[0]) {  // (2), ambient order x, y, z, w
            const Eigen::Vector3d dv =
                -2.0 * w * c.u.cross(c.a) +
                2.0 * (v.dot(c.a) * c.u + c.u.dot(v) * c.a - 2.0 * c.u.dot(c.a) * v);
            double* J = jacobians[0] + 4 * i;
            J[0] = c.s * dv.x();
            J[1] = c.s * dv.y();
            J[2] = c.s * dv.z();
            J[3] = c.s * 2.0 * c.u.dot(v.cross(c.a));
        }
        if (jacobians[1]) {
            double* J = jacobians[1] + 3 * i;
            J[0] = c.s * c.u.x();
            J[1] = c.s * c.u.y();
            J[2] = c.s * c.u.z();
        }
    }
    return true;
}

}  // namespace pickcell
