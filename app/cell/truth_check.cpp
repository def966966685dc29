#include "app/cell/truth_check.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace pickcell {

PoseError poseError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_true,
                    const std::vector<sim::Symmetry>& symmetries) {
    PoseError e;
    e.translation_mm = (T_est.translation() - T_true.translation()).norm();
    const std::vector<Eigen::Matrix3d> group = sim::discreteSymmetryGroup(symmetries);
    const Eigen::Matrix3d Q0 = T_true.linear().transpose() * T_est.linear();
    double best = M_PI;
    for (const Eigen::Matrix3d& S : group) {
        const Eigen::Matrix3d Q = Q0 * S.transpose();
        double angle = Eigen::AngleAxisd(Q).angle();
        for (const sim::Symmetry& s : symmetries) {
            if (s.kind != sim::Symmetry::Kind::kContinuous) continue;
            const Eigen::Vector3d a = s.axis.normalized();
            angle = std::min(angle, std::acos(std::clamp(a.dot(Q * a), -1.0, 1.0)));
        }
        best = std::min(best, angle);
    }
    e.rotation_deg = best * 180.0 / M_PI;
    return e;
}

int majorityPart(const sim::GroundTruth& truth, const CellIndices& cells) {
    std::map<int, int> votes;
    for (CellIndex i : cells) ++votes[truth.labels[static_cast<std::size_t>(i)]];
    int best = -1, best_votes = 0, total = 0;
    for (const auto& [label, n] : votes) {
        total += n;
        if (label >= 0 && n > best_votes) {
            best = label;
            best_votes = n;
        }
    }
    return 2 * best_votes > total ? best : -1;
}

PickCheck checkPick(const sim::GroundTruth& truth, const CellIndices& cells,
                    const std::string& part_name, const Eigen::Isometry3d& T_world_model,
                    const PickTolerance& tolerance) {
    PickCheck c;
    c.part = majorityPart(truth, cells);
    if (c.part < 0) {
        c.reason = "no part";
        c.message = "the cluster is mostly plate or missing data: no part";
        return c;
    }
    const sim::PartTruth& gt = truth.parts[static_cast<std::size_t>(c.part)];
    c.error = poseError(T_world_model, gt.T_world_part, gt.symmetries);
    char detail[96];
    std::snprintf(detail, sizeof detail, "%.3f mm, %.3f deg", c.error.translation_mm,
                  c.error.rotation_deg);
    if (gt.name != part_name) {
        c.reason = "wrong part";
        c.message = "picked as '" + part_name + "' but the part is '" + gt.name + "'";
    } else if (!gt.pickable) {
        c.reason = "covered part";
        c.message = "part " + std::to_string(c.part) + " is covered by another part";
    } else if (c.error.translation_mm >= tolerance.translation_mm ||
               c.error.rotation_deg >= tolerance.rotation_deg) {
        c.reason = "pose error";
        c.message = std::string("pose error ") + detail + " is over the tolerance";
    } else {
        c.ok = true;
        c.reason.clear();
        c.message = std::string("right part, pose within ") + detail;
    }
    return c;
}

}  // namespace pickcell
