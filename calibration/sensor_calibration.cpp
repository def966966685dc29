#include "calibration/sensor_calibration.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/yaml_file.h"
#include "core/error.h"

namespace pickcell {
namespace {

// One used cell: its nominal point, column and the height of its gauge level.
struct GaugeCell {
    double x, y, z;
    int col;
    int level;
};

// Residual of one cell against the height h of its level (the model of the header):
//   r = s z + o + tan(a) x + tan(b) y + k[c] - h
// with p = (s, o, a, b) and k = k[c], the cell's column correction.
struct GaugeCellCost {
    GaugeCellCost(double x, double y, double z, double h) : x(x), y(y), z(z), h(h) {}

    template <class T>
    bool operator()(const T* p, const T* k, T* r) const {
        r[0] = p[0] * z + p[1] + ceres::tan(p[2]) * x + ceres::tan(p[3]) * y + k[0] - h;
        return true;
    }

    static ceres::CostFunction* Create(double x, double y, double z, double h) {
        return new ceres::AutoDiffCostFunction<GaugeCellCost, 1, 4, 1>(
            new GaugeCellCost(x, y, z, h));
    }

    double x, y, z, h;
};

// The table's prior, r = k[c] / sigma. A constant and a slope along x in k are
// the same as o and tan(a), so the data leave them free; this prior takes the
// smallest table, which puts the mean and trend of a bow into o and a.
struct ColumnPrior {
    explicit ColumnPrior(double sigma) : sigma(sigma) {}

    template <class T>
    bool operator()(const T* k, T* r) const {
        r[0] = k[0] / T(sigma);
        return true;
    }

    static ceres::CostFunction* Create(double sigma) {
        return new ceres::AutoDiffCostFunction<ColumnPrior, 1, 1>(new ColumnPrior(sigma));
    }

    double sigma;
};

double modelZ(const SensorCalibration& c, double x, double y, double z) {
    return c.range_scale * z + c.range_offset_mm + std::tan(c.tilt_x_rad) * x +
           std::tan(c.tilt_y_rad) * y;
}

// Levels of the gauge, ascending: the plate (0) and every step top.
std::vector<double> gaugeLevels(const StepGauge& gauge) {
    std::vector<double> levels{0.0};
    for (const StepGauge::Step& s : gauge.steps) levels.push_back(s.height_mm);
    std::sort(levels.begin(), levels.end());
    return levels;
}

// Nearest level to z, or -1 when farther than gate.
int nearestLevel(const std::vector<double>& levels, double z, double gate) {
    int best = -1;
    double best_d = gate;
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const double d = std::abs(z - levels[k]);
        if (d <= best_d) {
            best_d = d;
            best = static_cast<int>(k);
        }
    }
    return best;
}

// Valid cells off the step edges: a cell whose 4-neighbour is missing or more
// than `gate` away in nominal z sits where the camera mixes two levels
// (method.md: mixed points at height steps) and would only bias the fit.
CellIndices interiorCells(const RangeMap& scan, double gate) {
    CellIndices out;
    const auto near = [&](const Point3f& p, int r, int c) {
        if (r < 0 || c < 0 || r >= scan.rows() || c >= scan.cols()) return true;
        const Point3f& q = scan.at(r, c);
        return q.valid() && std::abs(q.z - p.z) <= gate;
    };
    for (int r = 0; r < scan.rows(); ++r) {
        for (int c = 0; c < scan.cols(); ++c) {
            const Point3f& p = scan.at(r, c);
            if (p.valid() && near(p, r - 1, c) && near(p, r + 1, c) && near(p, r, c - 1) &&
                near(p, r, c + 1))
                out.push_back(scan.index(r, c));
        }
    }
    return out;
}

}  // namespace

SensorCalibrationResult fitSensorCalibration(const RangeMap& scan, const StepGauge& gauge,
                                             const SensorCalibrationParams& params) {
    SensorCalibrationResult out;
    std::string why;
    if (!isValid(params, &why)) {
        out.message = "invalid parameters: " + why;
        return out;
    }
    if (static_cast<int>(gauge.steps.size()) < params.min_steps) {
        out.message = "the gauge has " + std::to_string(gauge.steps.size()) + " steps; at least " +
                      std::to_string(params.min_steps) +
                      " of distinct heights are needed to separate range scale from offset";
        return out;
    }
    const std::vector<double> levels = gaugeLevels(gauge);
    double min_gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < levels.size(); ++k)
        min_gap = std::min(min_gap, levels[k] - levels[k - 1]);
    if (!(min_gap > 0.0)) {
        out.message = "the gauge has two levels of the same height (steps must differ and be > 0)";
        return out;
    }

    const double gate = params.gate_fraction * min_gap;
    const CellIndices interior = interiorCells(scan, gate);
    if (interior.empty()) {
        const bool any = std::any_of(scan.cells().begin(), scan.cells().end(),
                                     [](const Point3f& p) { return p.valid(); });
        out.message = any ? "the gauge scan has no cell off the step edges (too noisy?)"
                          : "the gauge scan has no valid cells (all NaN)";
        return out;
    }
    // The fit runs on every row_stride-th row: an even subsample that keeps
    // every column (the table needs them all).
    const std::size_t row_stride =
        std::max<std::size_t>(1, interior.size() / static_cast<std::size_t>(params.max_cells));
    std::vector<Point3f> cells;
    std::vector<int> cols;
    for (const CellIndex i : interior) {
        if (static_cast<std::size_t>(scan.rowOf(i)) % row_stride != 0) continue;
        cells.push_back(scan[i]);
        cols.push_back(scan.colOf(i));
    }

    // Initial guess: s = 1, and o puts the plate, the lowest large population,
    // at 0 (the 2 % quantile ignores low outliers). The step heights must
    // appear above it, else the scan is flat or the gauge is not in it.
    std::vector<double> z;
    for (const Point3f& p : cells) z.push_back(p.z);
    std::sort(z.begin(), z.end());
    const double z_low = z[z.size() / 50];
    const double z_high = z[z.size() - 1 - z.size() / 50];
    if (z_high - z_low < 0.5 * levels[1]) {
        std::ostringstream s;
        s << "the gauge scan is flat (heights span " << z_high - z_low << " mm; the lowest step is "
          << levels[1] << " mm): is the gauge in the scan?";
        out.message = s.str();
        return out;
    }
    SensorCalibration cal;
    cal.range_offset_mm = -z_low;
    double p[4] = {1.0, -z_low, 0.0, 0.0};
    std::vector<double> k(static_cast<std::size_t>(scan.cols()), 0.0);

    // Assignment and fit alternate until no cell changes level.
    std::vector<int> assigned(cells.size(), -2);
    std::vector<GaugeCell> used;
    for (out.rounds = 1; out.rounds <= params.max_rounds; ++out.rounds) {
        bool changed = false;
        used.clear();
        for (std::size_t i = 0; i < cells.size(); ++i) {
            const Point3f& c = cells[i];
            const double zc = modelZ(cal, c.x, c.y, c.z) + k[static_cast<std::size_t>(cols[i])];
            const int level = nearestLevel(levels, zc, gate);
            changed |= level != assigned[i];
            assigned[i] = level;
            if (level >= 0) used.push_back({c.x, c.y, c.z, cols[i], level});
        }
        if (!changed) break;
        out.cells_per_level.assign(levels.size(), 0);
        std::vector<int> per_column(k.size(), 0);
        for (const GaugeCell& g : used) {
            ++out.cells_per_level[static_cast<std::size_t>(g.level)];
            ++per_column[static_cast<std::size_t>(g.col)];
        }
        for (std::size_t l = 0; l < levels.size(); ++l) {
            const int seen_cells = out.cells_per_level[l] * static_cast<int>(row_stride);
            if (seen_cells < params.min_cells_per_level) {
                std::ostringstream s;
                s << "gauge level " << levels[l] << " mm (" << (l == 0 ? "the plate" : "a step")
                  << ") is seen by only " << seen_cells << " cells (need "
                  << params.min_cells_per_level
                  << "): is the whole gauge in the scan, and do its heights match the gauge file?";
                out.message = s.str();
                return out;
            }
        }
        ceres::Problem problem;
        for (const GaugeCell& g : used) {
            problem.AddResidualBlock(GaugeCellCost::Create(g.x, g.y, g.z, levels[g.level]),
                                     new ceres::HuberLoss(params.huber_mm), p,
                                     &k[static_cast<std::size_t>(g.col)]);
        }
        for (std::size_t c = 0; c < k.size(); ++c) {
            if (!per_column[c]) continue;
            if (params.column_table && per_column[c] >= params.min_cells_per_column) {
                problem.AddResidualBlock(ColumnPrior::Create(params.column_prior_mm), nullptr,
                                         &k[c]);
            } else {
                k[c] = 0.0;
                problem.SetParameterBlockConstant(&k[c]);
            }
        }
        // Every residual touches p and one k[c]: the Schur complement
        // eliminates the k blocks and leaves a 4 x 4 system.
        ceres::Solver::Options options;
        options.linear_solver_type = params.column_table ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
        options.max_num_iterations = 50;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        if (!summary.IsSolutionUsable()) {
            out.message = "the Ceres fit failed: " + summary.message;
            return out;
        }
        cal.range_scale = p[0];
        cal.range_offset_mm = p[1];
        cal.tilt_x_rad = p[2];
        cal.tilt_y_rad = p[3];
    }
    out.rounds = std::min(out.rounds, params.max_rounds);
    if (!(cal.range_scale > 0.0)) {
        out.message = "the fitted range scale is not positive: the gauge heights do not match";
        return out;
    }
    if (params.column_table) cal.column_correction_mm = k;

    double sum2 = 0.0;
    for (const GaugeCell& g : used) {
        const double r =
            modelZ(cal, g.x, g.y, g.z) + k[static_cast<std::size_t>(g.col)] - levels[g.level];
        sum2 += r * r;
        out.max_abs_mm = std::max(out.max_abs_mm, std::abs(r));
    }
    out.used_cells = static_cast<int>(used.size());
    out.rms_mm = std::sqrt(sum2 / static_cast<double>(used.size()));
    out.calibration = cal;
    std::ostringstream s;
    s << "range scale " << cal.range_scale << ", offset " << cal.range_offset_mm << " mm, tilt "
      << cal.tilt_x_rad * 180.0 / M_PI << " / " << cal.tilt_y_rad * 180.0 / M_PI
      << " deg (x / y), rms " << out.rms_mm << " mm, max " << out.max_abs_mm << " mm over "
      << out.used_cells << " cells";
    if (out.rms_mm > params.max_rms_mm) {
        out.message = "fit refused: " + s.str() + " (rms above max_rms_mm " +
                      std::to_string(params.max_rms_mm) + ")";
        return out;
    }
    out.ok = true;
    out.message = s.str();
    return out;
}

CalibratedMap calibrateMap(const RangeMap& map, const SensorCalibration& cal) {
    CalibratedMap out;
    const bool table = !cal.column_correction_mm.empty();
    if (table && cal.column_correction_mm.size() != static_cast<std::size_t>(map.cols())) {
        out.message = "the sensor calibration's column table has " +
                      std::to_string(cal.column_correction_mm.size()) + " columns, the scan has " +
                      std::to_string(map.cols()) + " (calibrated with another ROI?)";
        return out;
    }
    out.map = map;
    for (std::size_t i = 0; i < out.map.size(); ++i) {
        Point3f& p = out.map[static_cast<CellIndex>(i)];
        if (!p.valid()) continue;
        const double k = table ? cal.column_correction_mm[static_cast<std::size_t>(
                                     map.colOf(static_cast<CellIndex>(i)))]
                               : 0.0;
        p.z = static_cast<float>(modelZ(cal, p.x, p.y, p.z) + k);
    }
    out.ok = true;
    out.message = "calibrated";
    return out;
}

StepGauge loadStepGauge(const std::string& path) {
    const YAML::Node root = loadYamlMapping(path, "gauge file");
    for (const auto& kv : root) {
        const std::string key = kv.first.as<std::string>();
        if (key != "format" && key != "steps")
            throw FileError(path, "gauge: unknown key '" + key + "' (known: format, steps)");
    }
    if (root["format"].as<std::string>("") != "pickcell-gauge-1")
        throw FileError(path, "gauge: 'format' must be pickcell-gauge-1");
    const YAML::Node steps = root["steps"];
    if (!steps || !steps.IsSequence())
        throw FileError(path, "gauge: 'steps' must be a list of {height_mm, width_mm}");
    StepGauge gauge;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const std::string name = "steps[" + std::to_string(i) + "]";
        if (!steps[i].IsMap()) throw FileError(path, "gauge: '" + name + "' must be a mapping");
        StepGauge::Step s;
        for (const auto& kv : steps[i]) {
            const std::string key = kv.first.as<std::string>();
            double* field = key == "height_mm"  ? &s.height_mm
                            : key == "width_mm" ? &s.width_mm
                                                : nullptr;
            if (!field)
                throw FileError(path, "gauge: unknown key '" + name + "." + key +
                                          "' (known: height_mm, width_mm)");
            *field = kv.second.as<double>(std::nan(""));
            if (!(std::isfinite(*field) && *field > 0.0))
                throw FileError(path, "gauge: '" + name + "." + key + "' must be a number > 0");
        }
        if (!(s.height_mm > 0.0))
            throw FileError(path, "gauge: '" + name + ".height_mm' is missing");
        gauge.steps.push_back(s);
    }
    return gauge;
}

}  // namespace pickcell
