#include "calibration/sensor_to_world.h"

#include <cassert>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace pickcell {

SensorToWorld sensorToWorld(const LinearAxis& coordinate_a, const LinearAxis& coordinate_c,
                            int roi_offset) {
    SensorToWorld s;
    s.x.scale = coordinate_a.scale;
    s.x.offset = coordinate_a.apply(roi_offset);
    s.z = coordinate_c;
    return s;
}

ColumnCorrection loadColumnCorrection(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw FileError(path, "cannot open the per-column correction file");
    ColumnCorrection c;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const std::size_t first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        std::istringstream s(line);
        double v = 0.0;
        std::string rest;
        if (!(s >> v) || (s >> rest) || !std::isfinite(v))
            throw FileError(path, "line " + std::to_string(n) + " ('" + line +
                                      "') is not one finite z offset in mm");
        c.z_offset_mm.push_back(v);
    }
    if (c.z_offset_mm.empty()) throw FileError(path, "holds no per-column z offset");
    return c;
}

CellMapping cellMapping(const SensorToWorld& s, int cols, uint16_t missing_value,
                        const ColumnCorrection& correction, int roi_offset) {
    CellMapping m;
    m.z = s.z;
    m.missing_value = missing_value;
    m.x_mm.resize(static_cast<std::size_t>(cols));
    // Same expression as toRangeMap(), so the float is the same to the bit.
    for (int c = 0; c < cols; ++c) m.x_mm[c] = static_cast<float>(s.x.apply(c));
    if (!correction.empty()) {
        assert(roi_offset >= 0 &&
               static_cast<std::size_t>(roi_offset + cols) <= correction.z_offset_mm.size());
        m.z_offset_mm.assign(correction.z_offset_mm.begin() + roi_offset,
                             correction.z_offset_mm.begin() + roi_offset + cols);
    }
    return m;
}

void mapProfiles(const CellMapping& m, const uint16_t* raw, const RowInfo* rows, int profiles,
                 Point3f* out) {
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    const std::size_t cols = m.x_mm.size();
    const float* x = m.x_mm.data();
    const double z_offset = m.z.offset, z_scale = m.z.scale;
    const uint16_t missing = m.missing_value;
    // Branch-free selects over plain arrays: the loop is bound by the 12 bytes written per
    // cell, not by arithmetic; a branch per cell would mispredict along shadow edges.
    for (int k = 0; k < profiles; ++k) {
        const float y = static_cast<float>(rows[k].y_mm);
        const uint16_t* in = raw + k * cols;
        Point3f* o = out + k * cols;
        if (m.z_offset_mm.empty()) {
            for (std::size_t c = 0; c < cols; ++c) {
                const bool seen = in[c] != missing;
                const float z = static_cast<float>(z_offset + z_scale * in[c]);
                o[c].x = seen ? x[c] : kNaN;
                o[c].y = seen ? y : kNaN;
                o[c].z = seen ? z : kNaN;
            }
        } else {
            const double* dz = m.z_offset_mm.data();
            for (std::size_t c = 0; c < cols; ++c) {
                const bool seen = in[c] != missing;
                const float z = static_cast<float>(z_offset + z_scale * in[c] + dz[c]);
                o[c].x = seen ? x[c] : kNaN;
                o[c].y = seen ? y : kNaN;
                o[c].z = seen ? z : kNaN;
            }
        }
    }
}

}  // namespace pickcell
