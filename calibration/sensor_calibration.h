#pragma once
// Sensor calibration from a scan of a step gauge (issue #7, method.md §1).
//
// The camera's Scan3d scale/offset (sensor_to_world.h) turn a raw range value
// into a nominal height z. A real cell adds what the vendor calibration does
// not know: a range scale and offset error, and a laser plane / sensor that is
// not parallel to the plate, so the plate and every part look tilted. A step
// gauge (flat steps of known heights above the plate) fixes them. The model,
// per valid cell (x, y, z nominal, column c):
//
//   z_cal = s z + o + tan(a) x + tan(b) y + k[c]
//
//   s      range scale (1 = the camera is right)
//   o      range offset, mm (puts the plate at z = 0)
//   a, b   tilt of the laser plane about y (slope along the laser line x) and
//          about x (slope along the scan direction y), rad
//   k[c]   optional per-column correction table, mm (a bowed laser line)
//
// The tilts are small (a few degrees): they also shift x by about tan(a) z,
// which is below one column for gauge heights under ~20 mm and not modelled.
//
// The fit: cells at step edges (mixed points) are left out; every other cell
// is assigned the gauge level nearest to its current z_cal, and s, o, a, b and
// k are the Ceres least-squares fit (Huber loss, so outliers do not pull) of
// z_cal to the assigned heights; assignment and fit alternate until no cell
// changes level. k is fitted jointly with s: the steps run along x, so a bow
// along x fitted afterwards would bias s. A constant or a slope in k is the
// same as o or a, so a weak prior on k takes the smallest table: with the
// table on, o and a include the mean and trend of the bow.
#include <string>
#include <vector>

#include "core/params.h"
#include "core/range_map.h"

namespace pickcell {

// The gauge as built: steps side by side along x on the plate.
struct StepGauge {
    struct Step {
        double height_mm = 0.0;  // top of the step above the plate
        double width_mm = 0.0;   // extent along x (informative; the fit uses heights)
    };
    std::vector<Step> steps;
};

// What the fit recovers, and what calibrateMap() applies.
struct SensorCalibration {
    double range_scale = 1.0;                  // s
    double range_offset_mm = 0.0;              // o
    double tilt_x_rad = 0.0;                   // a: about y, slope dz/dx = tan(a)
    double tilt_y_rad = 0.0;                   // b: about x, slope dz/dy = tan(b)
    std::vector<double> column_correction_mm;  // k[c], empty = none; else one per column
};

struct SensorCalibrationParams {
    int min_steps = 2;              // fewer distinct steps cannot separate scale from offset
    int min_cells_per_level = 200;  // a level (plate or step) seen by fewer cells is "missing"
    double huber_mm = 0.1;          // Huber loss scale: residuals beyond it count linearly
    double gate_fraction = 0.3;     // cells farther than this share of the smallest level
                                    // gap from their level are not used (edges, outliers)
    int max_rounds = 10;            // assignment / fit alternations
    bool column_table = true;       // also estimate k[c]
    int min_cells_per_column = 20;  // a column with fewer used cells keeps k[c] = 0
    double column_prior_mm = 10.0;  // prior sigma of k[c] (only fixes the table's mean/trend)
    double max_rms_mm = 0.5;        // a fit worse than this is refused
    int max_cells = 100000;         // cells of the fit (every n-th row), for speed

    template <class V>
    void visit(V& v) {
        v.number("min_steps", min_steps, "steps of distinct heights the gauge needs", 1, 100, "");
        v.number("min_cells_per_level", min_cells_per_level, "cells a gauge level needs", 1,
                 100000000, "cells");
        v.number("huber_mm", huber_mm, "Huber loss scale", 1e-4, 100.0, "mm");
        v.number("gate_fraction", gate_fraction, "assignment gate, share of the smallest gap", 0.01,
                 0.5, "");
        v.number("max_rounds", max_rounds, "assignment / fit alternations", 1, 100, "");
        v.flag("column_table", column_table, "estimate the per-column table");
        v.number("min_cells_per_column", min_cells_per_column, "cells a table column needs", 1,
                 1000000, "cells");
        v.number("column_prior_mm", column_prior_mm, "prior sigma of the table", 1e-3, 1e3, "mm");
        v.number("max_rms_mm", max_rms_mm, "largest RMS of an accepted fit", 1e-4, 100.0, "mm");
        v.number("max_cells", max_cells, "cells of the fit", 100, 100000000, "cells");
    }
};

struct SensorCalibrationResult {
    bool ok = false;
    std::string message = "fitSensorCalibration was not called";
    SensorCalibration calibration;
    double rms_mm = 0.0;      // RMS of used cells after the fit (table included)
    double max_abs_mm = 0.0;  // largest |residual| of used cells
    int used_cells = 0;
    int rounds = 0;
    std::vector<int> cells_per_level;  // plate first, then each step
};

// Fits the model to a map of the gauge (nominal Scan3d calibration, as
// toRangeMap() gives it). Refuses (ok = false, message) an empty or all-NaN
// map, a flat scan, a gauge with fewer than min_steps steps or levels missing
// from the scan, and a fit whose RMS exceeds max_rms_mm.
SensorCalibrationResult fitSensorCalibration(const RangeMap& gauge_scan, const StepGauge& gauge,
                                             const SensorCalibrationParams& params);

struct CalibratedMap {
    bool ok = false;
    std::string message = "calibrateMap was not called";
    RangeMap map;
};

// z_cal of every valid cell. Fails if the table's length is not the map's width.
CalibratedMap calibrateMap(const RangeMap& map, const SensorCalibration& calibration);

// gauge.yaml (docs/formats.md). Throws FileError naming the file and the key.
StepGauge loadStepGauge(const std::string& path);

}  // namespace pickcell
