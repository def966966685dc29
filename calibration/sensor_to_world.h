#pragma once
// Sensor (column, raw range value) -> world (x, z), from the SFNC Scan3d features.
//
// A Ranger3-class camera reports, per coordinate, world = offset + scale * sensor:
// CoordinateA maps the sensor column (full-sensor index) to x, CoordinateC maps the raw
// 16-bit range value to z. A recording stores columns of the ROI only, so x's offset is
// moved to the ROI's first column:  x(c) = offsetA + scaleA * (roi_offset + c).
#include "core/recording.h"

namespace pickcell {

SensorToWorld sensorToWorld(const LinearAxis& coordinate_a, const LinearAxis& coordinate_c,
                            int roi_offset);

}  // namespace pickcell
