#include "matching/pose.h"

#include <cmath>

namespace pickcell {

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
    const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
    return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Matrix3d fromRollPitchYaw(double roll, double pitch, double yaw) {
    return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
}

Eigen::Isometry3d canonicalPose(const Eigen::Isometry3d& T, const Symmetry& sym) {
    if (sym.kind == Symmetry::Kind::kNone) return T;
    const Eigen::Vector3d axis = sym.axis.normalized();
    auto about_axis = [&](double phi) {  // rotation about the axis through sym.point
        Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
        S.linear() = Eigen::AngleAxisd(phi, axis).toRotationMatrix();
        S.translation() = sym.point - S.linear() * sym.point;
        return S;
    };
    auto trace = [&](double phi) { return (T.linear() * about_axis(phi).linear()).trace(); };
    double phi = 0.0;
    if (sym.kind == Symmetry::Kind::kContinuous) {
        const double f0 = trace(0.0), fpi = trace(M_PI), fh = trace(M_PI / 2);
        const double A = 0.5 * (f0 + fpi), B = 0.5 * (f0 - fpi), C = fh - A;
        phi = std::atan2(C, B);
    } else {
        double best = -1e9;
        for (int k = 0; k < sym.order; ++k) {
            const double p = 2.0 * M_PI * k / sym.order;
            if (trace(p) > best + 1e-12) best = trace(p), phi = p;
        }
    }
    return T * about_axis(phi);
}

}  // namespace pickcell
