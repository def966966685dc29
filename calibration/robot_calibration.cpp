#include "calibration/robot_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/SVD>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace pickcell {
namespace {

// Residual of one pair, r = R(w) p_world + t - p_robot, with w the angle-axis
// vector of R and q = (w, t).
struct PairCost {
    PairCost(const Eigen::Vector3d& w, const Eigen::Vector3d& r) : world(w), robot(r) {}

    template <class T>
    bool operator()(const T* q, T* r) const {
        const T p[3] = {T(world.x()), T(world.y()), T(world.z())};
        T rp[3];
        ceres::AngleAxisRotatePoint(q, p, rp);
        for (int k = 0; k < 3; ++k) r[k] = rp[k] + q[3 + k] - T(robot[k]);
        return true;
    }

    static ceres::CostFunction* Create(const PointPair& pair) {
        return new ceres::AutoDiffCostFunction<PairCost, 3, 6>(
            new PairCost(pair.p_world, pair.p_robot));
    }

    Eigen::Vector3d world, robot;
};

// RMS distance of the points from their best-fit line: the second singular
// value of the centred points over sqrt(n). Zero for collinear points.
double spreadOffLine(const Eigen::Matrix3Xd& p) {
    const Eigen::Matrix3Xd centred = p.colwise() - p.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
    return svd.singularValues()[1] / std::sqrt(static_cast<double>(p.cols()));
}

}  // namespace

RobotCalibrationResult fitRobotCalibration(const std::vector<PointPair>& pairs,
                                           const RobotCalibrationParams& params) {
    RobotCalibrationResult out;
    std::string why;
    if (!isValid(params, &why)) {
        out.message = "invalid parameters: " + why;
        return out;
    }
    const int n = static_cast<int>(pairs.size());
    if (n < params.min_pairs) {
        out.message = "robot calibration needs at least " + std::to_string(params.min_pairs) +
                      " point pairs, got " + std::to_string(n);
        return out;
    }
    Eigen::Matrix3Xd world(3, n), robot(3, n);
    for (int i = 0; i < n; ++i) {
        world.col(i) = pairs[static_cast<std::size_t>(i)].p_world;
        robot.col(i) = pairs[static_cast<std::size_t>(i)].p_robot;
        if (!world.col(i).allFinite() || !robot.col(i).allFinite()) {
            out.message = "pair " + std::to_string(i + 1) + " has a coordinate that is not finite";
            return out;
        }
    }
    for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
            for (const auto* set : {&world, &robot}) {
                if ((set->col(i) - set->col(j)).norm() < params.min_separation_mm) {
                    out.message = "pairs " + std::to_string(i + 1) + " and " +
                                  std::to_string(j + 1) + " have coincident " +
                                  (set == &world ? "world" : "robot") + " points (closer than " +
                                  std::to_string(params.min_separation_mm) + " mm)";
                    return out;
                }
            }
        }
    }
    for (const auto* set : {&world, &robot}) {
        const double spread = spreadOffLine(*set);
        if (spread < params.min_spread_mm) {
            std::ostringstream s;
            s << "the " << (set == &world ? "world" : "robot")
              << " points are collinear (RMS distance from their line " << spread
              << " mm, need >= " << params.min_spread_mm
              << " mm): the rotation about that line is not determined; add marks off the line";
            out.message = s.str();
            return out;
        }
    }

    // Closed form (no scale: both sides are in mm), then the Ceres refinement.
    const Eigen::Matrix4d closed = Eigen::umeyama(world, robot, false);
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(closed.topLeftCorner<3, 3>()));
    const Eigen::Vector3d w0 = aa.angle() * aa.axis();
    const Eigen::Vector3d t0 = closed.topRightCorner<3, 1>();
    double q[6] = {w0.x(), w0.y(), w0.z(), t0.x(), t0.y(), t0.z()};
    ceres::Problem problem;
    for (const PointPair& p : pairs) {
        problem.AddResidualBlock(
            PairCost::Create(p),
            params.huber_mm > 0.0 ? new ceres::HuberLoss(params.huber_mm) : nullptr, q);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
        out.message = "the Ceres refinement failed: " + summary.message;
        return out;
    }
    const Eigen::Vector3d w(q[0], q[1], q[2]);
    out.T_robot_world.linear() =
        w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                       : Eigen::Matrix3d::Identity();
    out.T_robot_world.translation() = Eigen::Vector3d(q[3], q[4], q[5]);

    double sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
        const double r = (out.T_robot_world * world.col(i) - robot.col(i)).norm();
        out.residuals_mm.push_back(r);
        sum2 += r * r;
        if (r > out.max_mm) {
            out.max_mm = r;
            out.worst_pair = i;
        }
    }
    out.rms_mm = std::sqrt(sum2 / n);
    std::ostringstream s;
    s << n << " pairs, rms " << out.rms_mm << " mm, max " << out.max_mm << " mm (pair "
      << out.worst_pair + 1 << ")";
    if (out.max_mm > params.max_residual_mm) {
        out.message = "fit refused: " + s.str() + " exceeds max_residual_mm " +
                      std::to_string(params.max_residual_mm) +
                      ": a mark was touched or measured wrongly, or the pairs are mismatched";
        return out;
    }
    out.ok = true;
    out.message = s.str();
    return out;
}

std::vector<PointPair> loadPointPairs(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw FileError(path, "cannot open the point pairs file");
    std::vector<PointPair> pairs;
    std::string line;
    bool first = true;  // the first non-comment line may be a header of names
    for (int number = 1; std::getline(in, line); ++number) {
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::vector<double> v;
        std::stringstream fields(line);
        std::string field;
        bool numeric = true;
        while (std::getline(fields, field, ',')) {
            std::size_t used = 0;
            try {
                v.push_back(std::stod(field, &used));
            } catch (const std::exception&) {
                numeric = false;
                break;
            }
            if (field.find_first_not_of(" \t\r", used) != std::string::npos) numeric = false;
        }
        const bool header = first && !numeric;
        first = false;
        if (header) continue;
        if (!numeric || v.size() != 6) {
            throw FileError(path, "line " + std::to_string(number) +
                                      ": expected world_x,world_y,world_z,robot_x,robot_y,robot_z "
                                      "(6 numbers, mm), got '" +
                                      line + "'");
        }
        pairs.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
    }
    return pairs;
}

}  // namespace pickcell
