#include "segmentation/plate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

namespace pickcell {
namespace {

struct Plane {
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    double d = 0.0;
};

Eigen::Vector3d vec(const Point3f& p) { return {p.x, p.y, p.z}; }

// Plane through three points, normal up; nullopt-like: returns false if degenerate.
bool planeThrough(const Point3f& a, const Point3f& b, const Point3f& c, Plane* plane) {
    Eigen::Vector3d n = (vec(b) - vec(a)).cross(vec(c) - vec(a));
    const double len = n.norm();
    if (!(len > 1e-9)) return false;
    n /= len;
    if (n.z() < 0) n = -n;
    *plane = {n, n.dot(vec(a))};
    return true;
}

// Least-squares plane (total least squares) of the given cells: the normal is
// the eigenvector of the smallest eigenvalue of their covariance.
Plane leastSquaresPlane(const RangeMap& map, const CellIndices& cells) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (CellIndex i : cells) mean += vec(map[i]);
    mean /= static_cast<double>(cells.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (CellIndex i : cells) {
        const Eigen::Vector3d q = vec(map[i]) - mean;
        cov += q * q.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d n = eig.eigenvectors().col(0);
    if (n.z() < 0) n = -n;
    return {n, n.dot(mean)};
}

CellIndices inliersOf(const RangeMap& map, const CellIndices& cells, const Plane& plane,
                      double tolerance) {
    CellIndices in;
    for (CellIndex i : cells) {
        if (std::abs(plane.n.dot(vec(map[i])) - plane.d) <= tolerance) in.push_back(i);
    }
    return in;
}

// RANSAC on a subsample (hypotheses scored on at most 20 000 cells, enough to
// rank planes; the refit below uses every cell), then two least-squares refits
// on the inliers so the final plane does not depend on the winning triple.
PlateFit fitPlane(const RangeMap& map, const CellIndices& valid, const PlateParams& params) {
    PlateFit fit;
    std::mt19937 rng(static_cast<uint32_t>(params.seed));
    CellIndices sample = valid;
    if (sample.size() > 20000) {
        std::shuffle(sample.begin(), sample.end(), rng);
        sample.resize(20000);
    }
    std::uniform_int_distribution<std::size_t> pick(0, sample.size() - 1);
    Plane best;
    std::size_t best_count = 0;
    for (int it = 0; it < params.ransac_iterations; ++it) {
        Plane h;
        if (!planeThrough(map[sample[pick(rng)]], map[sample[pick(rng)]], map[sample[pick(rng)]],
                          &h)) {
            continue;
        }
        std::size_t count = 0;
        for (CellIndex i : sample) {
            count += std::abs(h.n.dot(vec(map[i])) - h.d) <= params.inlier_mm;
        }
        if (count > best_count) {
            best_count = count;
            best = h;
        }
    }
    if (best_count < 3) {
        fit.message = "plane fit: no plane hypothesis has 3 inliers";
        return fit;
    }
    CellIndices in = inliersOf(map, valid, best, params.inlier_mm);
    for (int refit = 0; refit < 2 && in.size() >= 3; ++refit) {
        best = leastSquaresPlane(map, in);
        in = inliersOf(map, valid, best, params.inlier_mm);
    }
    const double ratio = static_cast<double>(in.size()) / valid.size();
    if (in.size() < 3 || ratio < params.min_inlier_ratio) {
        fit.message = "plane fit: only " + std::to_string(in.size()) + " of " +
                      std::to_string(valid.size()) + " valid cells are inliers";
        return fit;
    }
    double sum2 = 0.0;
    for (CellIndex i : in) sum2 += std::pow(best.n.dot(vec(map[i])) - best.d, 2);
    for (int k = 0; k < 3; ++k) fit.model.normal[k] = best.n[k];
    fit.model.offset_mm = best.d;
    fit.model.rms_mm = std::sqrt(sum2 / in.size());
    fit.model.inliers = static_cast<int>(in.size());
    fit.ok = true;
    fit.message = "plane fitted";
    return fit;
}

}  // namespace

double PlateModel::height(const Point3f& p) const {
    if (method == "zmax") return p.z - z_max_mm;
    return normal[0] * p.x + normal[1] * p.y + normal[2] * p.z - offset_mm;
}

PlateFit fitPlate(const RangeMap& empty_plate, const PlateParams& params) {
    const CellIndices valid = validCells(empty_plate);
    if (valid.size() < 3) {
        PlateFit fit;
        fit.message = "empty-plate scan has " + std::to_string(valid.size()) + " valid cells";
        return fit;
    }
    double z_max = -std::numeric_limits<double>::infinity();
    for (CellIndex i : valid) z_max = std::max(z_max, static_cast<double>(empty_plate[i].z));
    PlateFit fit;
    if (params.method == "plane") {
        fit = fitPlane(empty_plate, valid, params);
    } else {
        fit.ok = true;
        fit.message = "z_max threshold";
        fit.model.inliers = static_cast<int>(valid.size());
    }
    fit.model.method = params.method;
    fit.model.z_max_mm = z_max;
    fit.model.valid_cells = static_cast<int>(valid.size());
    return fit;
}

PlateSubtraction subtractPlate(const RangeMap& scan, const PlateModel& model,
                               const PlateParams& params) {
    PlateSubtraction out;
    const auto& cells = scan.cells();
    // Height above the plane is linear in the point: h = n·p - d - margin, evaluated
    // in float (sub-micrometre error at plate scale) so the loop stays cheap.
    const bool zmax = model.method == "zmax";
    const float nx = zmax ? 0.0f : static_cast<float>(model.normal[0]);
    const float ny = zmax ? 0.0f : static_cast<float>(model.normal[1]);
    const float nz = zmax ? 1.0f : static_cast<float>(model.normal[2]);
    const float d =
        static_cast<float>((zmax ? model.z_max_mm : model.offset_mm) + params.margin_mm);
    out.object_cells.reserve(cells.size() / 4);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        const Point3f& p = cells[i];
        if (!p.valid()) continue;
        if (nx * p.x + ny * p.y + nz * p.z > d) {
            out.object_cells.push_back(static_cast<CellIndex>(i));
        } else {
            ++out.plate_cells;
        }
    }
    out.ok = true;
    out.message = std::to_string(out.object_cells.size()) + " object cells";
    return out;
}

}  // namespace pickcell
