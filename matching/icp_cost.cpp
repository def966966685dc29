#include "matching/icp_cost.h"

#include <Eigen/Geometry>

namespace pickcell {

bool IcpCost::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
    const Eigen::Map<const Eigen::Quaterniond> q(x[0]);
    const Eigen::Map<const Eigen::Vector3d> t(x[1]);
    const Eigen::Quaterniond qn = q.normalized();
    const Eigen::Matrix3d R = qn.toRotationMatrix();
    const Eigen::Vector3d v = qn.vec();
    const double w = qn.w();
    const std::vector<Correspondence>& corr = *corr_;
    for (std::size_t i = 0; i < corr.size(); ++i) {
        const Correspondence& c = corr[i];
        const Eigen::Vector3d Ra = R * c.a;
        residuals[i] = c.s * c.u.dot(Ra + t - c.b);  // (1)
        if (!jacobians) continue;
        if (jacobians[0]) {  // (2), ambient order x, y, z, w
            // 2 g, g = s (R a) x u
            const Eigen::Vector3d g2 = 2.0 * c.s * Ra.cross(c.u);
            const Eigen::Vector3d dv = w * g2 + g2.cross(v);
            double* J = jacobians[0] + 4 * i;
            J[0] = dv.x();
            J[1] = dv.y();
            J[2] = dv.z();
            J[3] = -g2.dot(v);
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
