#include "calibration/sensor_to_world.h"

namespace pickcell {

SensorToWorld sensorToWorld(const LinearAxis& coordinate_a, const LinearAxis& coordinate_c,
                            int roi_offset) {
    SensorToWorld s;
    s.x.scale = coordinate_a.scale;
    s.x.offset = coordinate_a.apply(roi_offset);
    s.z = coordinate_c;
    return s;
}

}  // namespace pickcell
