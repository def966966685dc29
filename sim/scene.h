#pragma once
// A scene: parts at rest on the plate of the cell, optionally inside a bin.
//
// Frames (mm): W is the global reference GR of method.md §1 (x along the
// laser line, y the scan direction, z up); the plate's top surface is the
// plane z = 0 of the plate frame, T_world_plate places it (a small tilt, an
// offset). Each part's pose is T_world_part, mapping the part frame P of its
// library model (parts.h) into W.
#include <map>
#include <string>
#include <vector>

#include "sim/mesh.h"

namespace pickcell::sim {

struct Bin {
    bool enabled = false;
    double inner_x_mm = 170.0;  // inside width along x
    double inner_y_mm = 170.0;  // inside length along y
    double wall_height_mm = 25.0;
    double wall_thickness_mm = 5.0;
};

// The plate tilted by small angles about x and y (radians) about its centre
// (x, y, 0) in W: T_world_plate = Trans(x, y, 0) Rx(tilt_x) Ry(tilt_y).
Eigen::Isometry3d platePose(const Eigen::Vector2d& center_mm, double tilt_x_rad = 0.0,
                            double tilt_y_rad = 0.0);

// The plate frame's origin is the centre of the plate's top surface; the
// default centres it under the default 192 x 192 mm field of SensorParams.
struct Plate {
    double size_x_mm = 260.0;
    double size_y_mm = 260.0;
    Eigen::Isometry3d T_world_plate = platePose({96.0, 96.0});
    Bin bin;  // centred on the plate
};

struct ScenePart {
    std::string name;  // a PartLibrary name
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();
};

struct Scene {
    uint64_t seed = 0;  // the seed that generated it (informative)
    Plate plate;
    std::vector<ScenePart> parts;
    // Parts loaded from files, name -> path; the library must hold them too.
    std::map<std::string, std::string> mesh_files;
};

// The plate (a thin slab whose top is z = 0 in the plate frame) and the bin
// walls, in W.
Mesh plateMesh(const Plate& plate);

// YAML with keys format: pickcell-scene, format_version, seed, plate, parts
// (name, T_world_part as 16 numbers, row-major 4x4), mesh_files. Throws
// FileError naming the file and the key on any problem.
void saveScene(const Scene& scene, const std::string& path);
Scene loadScene(const std::string& path);
std::string sceneToYaml(const Scene& scene);

}  // namespace pickcell::sim
