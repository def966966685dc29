#pragma once
// Params owned by the application itself: the robot link and the outputs.
#include <string>
#include <vector>

namespace pickcell {

// `robot`: how poses reach the robot (docs/robot-protocol.md).
struct RobotParams {
    std::string listen_address = "127.0.0.1";  // cell server address
    int port = 5020;                           // cell server TCP port
    std::string rotation = "zyx_deg";          // rotation convention of emitted poses
    std::string reply_format = "json";         // default reply format of a new connection
    // T_robot_world, row-major 4x4 (mm); identity until the robot is calibrated.
    std::vector<double> T_robot_world = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    template <class V>
    void visit(V& v) {
        v.text("listen_address", listen_address, "address the cell server listens on");
        v.number("port", port, "TCP port of the cell server", 1, 65535, "");
        v.choice("rotation", rotation,
                 "rotation convention: xyz_deg / zyx_deg Euler angles, quaternion, rotvec",
                 {"xyz_deg", "zyx_deg", "quaternion", "rotvec"});
        v.choice("reply_format", reply_format, "json or csv replies by default", {"json", "csv"});
        v.list("T_robot_world", T_robot_world, "world -> robot base, row-major 4x4, mm", 16);
    }
};

// `calibration`: the cell's calibration.yaml (docs/formats.md), written by
// `pickcell calibrate sensor|robot`. Its sensor correction is applied to every
// scan and its T_robot_world to every pose; a relative path is relative to the
// folder of cell.yaml.
struct CalibrationParams {
    std::string file;  // empty = nominal Scan3d sensor, robot.T_robot_world

    template <class V>
    void visit(V& v) {
        v.text("file", file,
               "calibration.yaml of pickcell calibrate sensor|robot (relative to cell.yaml); "
               "empty = none");
    }
};

// `outputs`: what a cycle writes.
struct OutputParams {
    std::string dir = "pickcell-out";  // result folder of `cycle` (overridden by --out)
    bool overlay_png = true;           // overlay.png: height image, clusters, picks
    bool clusters_ply = true;          // clusters.ply coloured by cluster
    bool disparity_maps = true;        // one disparity PNG per assigned cluster

    template <class V>
    void visit(V& v) {
        v.text("dir", dir, "result folder of a cycle (--out overrides it)");
        v.flag("overlay_png", overlay_png, "write overlay.png");
        v.flag("clusters_ply", clusters_ply, "write clusters.ply");
        v.flag("disparity_maps", disparity_maps, "write the disparity map of every match");
    }
};

}  // namespace pickcell
