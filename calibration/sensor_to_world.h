#pragma once
// Sensor (column, raw range value) -> world (x, z), from the SFNC Scan3d features.
//
// A Ranger3-class camera reports, per coordinate, world = offset + scale * sensor:
// CoordinateA maps the sensor column (full-sensor index) to x, CoordinateC maps the raw
// 16-bit range value to z. A recording stores columns of the ROI only, so x's offset is
// moved to the ROI's first column:  x(c) = offsetA + scaleA * (roi_offset + c).
//
// An optional per-column correction (a sensor calibration's residual, one z offset per
// sensor column) is added after the linear map:  z(c, v) = offsetC + scaleC v + dz[roi_offset + c].
#include <string>
#include <vector>

#include "core/range_map.h"
#include "core/recording.h"

namespace pickcell {

SensorToWorld sensorToWorld(const LinearAxis& coordinate_a, const LinearAxis& coordinate_c,
                            int roi_offset);

// z offsets in mm indexed by sensor column (not ROI column), so one table serves any ROI.
struct ColumnCorrection {
    std::vector<double> z_offset_mm;  // empty = no correction
    bool empty() const { return z_offset_mm.empty(); }
};

// Text file: one z offset (mm) per sensor column, one number per line, in column order;
// blank lines and lines starting with '#' are skipped. Throws FileError naming the file
// and the line for anything else (a non-number, a non-finite value, no value at all).
ColumnCorrection loadColumnCorrection(const std::string& path);

// Everything needed to turn raw profiles into map cells, fixed for one scan: the per-column
// x (and correction) is computed once, so the per-cell work is one multiply-add.
struct CellMapping {
    LinearAxis z;                     // raw value -> z, mm
    uint16_t missing_value = 0;       // raw value of "no data" -> NaN cell
    std::vector<float> x_mm;          // per ROI column
    std::vector<double> z_offset_mm;  // per ROI column; empty = no correction
};

// correction may be empty; otherwise it must cover sensor columns [roi_offset, roi_offset + cols)
// (checked by the caller: an assert here).
CellMapping cellMapping(const SensorToWorld& s, int cols, uint16_t missing_value,
                        const ColumnCorrection& correction = {}, int roi_offset = 0);

// Converts `profiles` consecutive profiles of m.x_mm.size() raw values each into cells:
// x from the column, y = float(rows[k].y_mm), z from the value; NaN in all three where the
// value is missing. Without a correction the cells are bit-identical to toRangeMap().
void mapProfiles(const CellMapping& m, const uint16_t* raw, const RowInfo* rows, int profiles,
                 Point3f* out);

}  // namespace pickcell
