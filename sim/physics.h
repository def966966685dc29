#pragma once
// Scenes from a rigid-body simulation (Bullet): parts dropped on the plate,
// or into a bin, come to rest touching, leaning on and lying on each other.
//
// Deterministic: one thread, a fixed time step, bodies added in a fixed
// order, every random choice a hash of the seed (random.h); the same seed
// gives the same poses bit for bit on the same build.
#include <string>
#include <vector>

#include "sim/parts.h"
#include "sim/scene.h"

namespace pickcell::sim {

struct DropParams {
    int parts = 12;
    std::string placement = "pile";  // pile: dropped over each other; separated: apart
    double region_x_mm = 170.0;      // drop region, centred on the plate
    double region_y_mm = 170.0;
    double drop_height_mm = 15.0;  // above the highest part so far (pile)
    double gap_mm = 4.0;           // least clearance between bounding spheres (separated)
    bool bin = false;              // walls around the plate's centre (Bin defaults)
    double plate_tilt_x_deg = 0.0;
    double plate_tilt_y_deg = 0.0;
    double time_step_s = 1.0 / 480.0;
    double spawn_interval_s = 0.3;  // simulated time between two drops (pile)
    double max_time_s = 30.0;       // give up settling after this much simulated time
    double friction = 0.6;
    double restitution = 0.05;
    // Rolling resistance: Bullet limits the rolling torque to coefficient x
    // normal force x 10 mm, i.e. a lever of 2 mm at 0.2. Without it a disc
    // landing on its rim rolls off the plate like a coin.
    double rolling_friction = 0.2;

    template <class V>
    void visit(V& v) {
        v.number("parts", parts, "parts to drop", 0, 500, "parts");
        v.choice("placement", placement, "how parts are placed", {"pile", "separated"});
        v.number("region_x_mm", region_x_mm, "drop region along x", 10.0, 2000.0, "mm");
        v.number("region_y_mm", region_y_mm, "drop region along y", 10.0, 2000.0, "mm");
        v.number("drop_height_mm", drop_height_mm, "drop height above the pile", 0.0, 1000.0, "mm");
        v.number("gap_mm", gap_mm, "clearance of separated parts", 0.0, 100.0, "mm");
        v.flag("bin", bin, "drop into a bin with walls");
        v.number("plate_tilt_x_deg", plate_tilt_x_deg, "plate tilt about x", -10.0, 10.0, "deg");
        v.number("plate_tilt_y_deg", plate_tilt_y_deg, "plate tilt about y", -10.0, 10.0, "deg");
        v.number("time_step_s", time_step_s, "fixed simulation step", 1e-4, 0.05, "s");
        v.number("spawn_interval_s", spawn_interval_s, "time between drops", 0.0, 10.0, "s");
        v.number("max_time_s", max_time_s, "simulated time limit", 0.1, 600.0, "s");
        v.number("friction", friction, "Coulomb friction coefficient", 0.0, 2.0, "");
        v.number("restitution", restitution, "bounciness", 0.0, 1.0, "");
        v.number("rolling_friction", rolling_friction, "rolling resistance", 0.0, 1.0, "");
    }
};

struct SceneResult {
    bool settled = false;  // every part came to rest within max_time_s
    std::string message = "not simulated";
    Scene scene;  // parts that ended on the plate (or in the bin)
    double simulated_s = 0.0;
    int lost_parts = 0;  // parts that fell off the plate and were dropped from the scene
};

// Drops p.parts parts, each kind drawn from `kinds` (all library parts if
// empty), onto plate (its pose and size; p.bin adds walls).
SceneResult generateScene(const PartLibrary& library, const DropParams& p, uint64_t seed,
                          const std::vector<std::string>& kinds = {}, const Plate& plate = {});

// Lets the parts of a scene settle from their current poses.
SceneResult settleScene(const Scene& scene, const PartLibrary& library, const DropParams& p);

// The scene without part `index` (a picked part), the rest re-settled.
SceneResult removePart(const Scene& scene, int index, const PartLibrary& library,
                       const DropParams& p);

}  // namespace pickcell::sim
