#pragma once
// A small sensor (100 x 100 mm, 0.2 mm cells) and scene builders shared by
// the simulator tests.
#include <cmath>

#include "sim/render.h"

namespace pickcell::sim::testing {

inline SensorParams smallSensor() {
    SensorParams p;
    p.columns = 500;
    p.x_spacing_mm = 0.2;
    p.profiles = 500;
    p.y_spacing_mm = 0.2;
    p.laser_x_mm = 50.0;
    return p;
}

inline Scene emptyScene() {
    Scene s;
    s.plate.size_x_mm = 140;
    s.plate.size_y_mm = 140;
    s.plate.T_world_plate = platePose({50, 50});
    return s;
}

inline Eigen::Isometry3d pose(double x, double y, double z, double rx_deg = 0, double rz_deg = 0) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(x, y, z));
    T.rotate(Eigen::AngleAxisd(rz_deg * M_PI / 180, Eigen::Vector3d::UnitZ()));
    T.rotate(Eigen::AngleAxisd(rx_deg * M_PI / 180, Eigen::Vector3d::UnitX()));
    return T;
}

inline double rawToZ(const Recording& rec, int r, int c) {
    const uint16_t v = rec.raw[static_cast<std::size_t>(r) * rec.cols + c];
    return v == 0 ? std::nan("") : rec.sensor_to_world.z.apply(v);
}

}  // namespace pickcell::sim::testing
