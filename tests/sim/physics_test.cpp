// Bullet scenes: parts come to rest on the plate, deterministically, and
// re-settle after a pick.
#include "sim/physics.h"

#include <gtest/gtest.h>

#include "sim/render.h"

namespace pickcell::sim {
namespace {

class Drops : public ::testing::Test {
  protected:
    const PartLibrary library = PartLibrary::standard();
    // Parts that settle quickly keep the suite fast; every kind is dropped in
    // SeparatedPartsRestApartOnThePlate.
    const std::vector<std::string> quick = {"box",  "washer", "hex_nut",
                                            "disc", "t_part", "l_bracket"};
};

// The lowest point of every part at rest lies on the plate (z = 0), up to the
// collision margin; no part floats.
void expectResting(const Scene& scene, const PartLibrary& library, double max_gap_mm) {
    for (const ScenePart& p : scene.parts) {
        const Mesh m = transformed(library.at(p.name).mesh, p.T_world_part);
        EXPECT_GT(bounds(m).min().z(), -0.6) << p.name << " sinks into the plate";
        EXPECT_LT(bounds(m).min().z(), max_gap_mm) << p.name << " floats";
    }
}

TEST_F(Drops, SeparatedPartsRestApartOnThePlate) {
    DropParams p;
    p.parts = 6;
    p.placement = "separated";
    const SceneResult r = generateScene(library, p, 3);
    ASSERT_TRUE(r.settled) << r.message;
    EXPECT_EQ(r.scene.parts.size(), 6u) << r.message;
    expectResting(r.scene, library, 0.6);  // each part lies on the plate itself
}

TEST_F(Drops, PileIsDeterministicAndStacks) {
    DropParams p;
    p.parts = 8;
    p.region_x_mm = 50;
    p.region_y_mm = 50;
    const SceneResult a = generateScene(library, p, 11, quick);
    const SceneResult b = generateScene(library, p, 11, quick);
    ASSERT_TRUE(a.settled) << a.message;
    ASSERT_EQ(a.scene.parts.size(), b.scene.parts.size());
    EXPECT_EQ(sceneToYaml(a.scene), sceneToYaml(b.scene));  // bit for bit
    const SceneResult c = generateScene(library, p, 12, quick);
    EXPECT_NE(sceneToYaml(a.scene), sceneToYaml(c.scene));
    // Eight parts dropped into a 50 mm square cannot all lie flat: some rest
    // on others, which the ground truth sees as over-relations.
    int highest = 0, over = 0;
    for (const ScenePart& s : a.scene.parts) {
        const Mesh m = transformed(library.at(s.name).mesh, s.T_world_part);
        highest += bounds(m).min().z() > 1.0;
    }
    EXPECT_GT(highest, 0);
    SensorParams sensor = idealSensor();
    sensor.profiles = 400;
    sensor.y_start_mm = 66;
    const RenderResult render_out = render(a.scene, library, sensor, 1);
    ASSERT_TRUE(render_out.ok);
    for (const PartTruth& t : render_out.truth.parts) over += static_cast<int>(t.occludes.size());
    EXPECT_GT(over, 0);
}

TEST_F(Drops, BinKeepsPartsInside) {
    DropParams p;
    p.parts = 12;
    p.bin = true;
    const SceneResult r = generateScene(library, p, 5, {"washer", "hex_nut", "pin"});
    ASSERT_TRUE(r.settled) << r.message;
    EXPECT_EQ(r.lost_parts, 0);
    const Eigen::Isometry3d T_plate_world = r.scene.plate.T_world_plate.inverse();
    for (const ScenePart& s : r.scene.parts) {
        const Mesh m = transformed(library.at(s.name).mesh, T_plate_world * s.T_world_part);
        EXPECT_LT(bounds(m).max().cwiseAbs().head<2>().maxCoeff(), 85.0 + 0.5) << s.name;
    }
}

TEST_F(Drops, RemovingAPartResettlesTheRest) {
    DropParams p;
    p.parts = 6;
    p.region_x_mm = 50;
    p.region_y_mm = 50;
    const SceneResult pile = generateScene(library, p, 21, quick);
    ASSERT_TRUE(pile.settled) << pile.message;
    const int n = static_cast<int>(pile.scene.parts.size());
    const SceneResult after = removePart(pile.scene, 0, library, p);
    ASSERT_TRUE(after.settled) << after.message;
    EXPECT_EQ(static_cast<int>(after.scene.parts.size()), n - 1);
    for (int i = 1; i < n; ++i) EXPECT_EQ(after.scene.parts[i - 1].name, pile.scene.parts[i].name);
    expectResting(after.scene, library, 60.0);
    EXPECT_FALSE(removePart(pile.scene, n, library, p).settled);
}

TEST_F(Drops, RejectsUnknownKindsAndBadParams) {
    DropParams p;
    EXPECT_NE(generateScene(library, p, 1, {"gear"}).message.find("gear"), std::string::npos);
    p.placement = "scatter";
    EXPECT_NE(generateScene(library, p, 1).message.find("placement"), std::string::npos);
}

}  // namespace
}  // namespace pickcell::sim
