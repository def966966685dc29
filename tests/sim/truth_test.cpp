// Ground truth on hand-built stacked scenes: who lies over whom, visibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "sim_fixture.h"

namespace pickcell::sim {
namespace {

using testing::pose;

class Stacks : public ::testing::Test {
  protected:
    const PartLibrary library = PartLibrary::standard();
    const SensorParams sensor = idealSensor(testing::smallSensor());
};

// 0: box on the plate (z 0..12); 1: disc on the box, overhanging its +x end
// (z 12..17); 2: washer on the disc (z 17..19.5); 3: a pin far away.
Scene stackedScene() {
    Scene s = testing::emptyScene();
    s.parts.push_back({"box", pose(40.1, 50.1, 6.0)});
    s.parts.push_back({"disc", pose(58.1, 50.1, 14.5)});
    s.parts.push_back({"washer", pose(60.1, 50.1, 18.25)});
    s.parts.push_back({"pin", pose(25.1, 85.0, 5.0, 0.0, 90.0)});
    s.parts.back().T_world_part.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
    return s;
}

TEST_F(Stacks, OverRelationsFollowTheStack) {
    const RenderResult out = render(stackedScene(), library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const auto& p = out.truth.parts;
    ASSERT_EQ(p.size(), 4u);
    EXPECT_EQ(p[0].occluded_by,
              std::vector<int>({1}));  // the washer sits inside the disc's outline
    EXPECT_TRUE(p[0].occludes.empty());
    EXPECT_EQ(p[1].occludes, std::vector<int>({0}));
    EXPECT_EQ(p[1].occluded_by, std::vector<int>({2}));
    EXPECT_EQ(p[2].occludes, std::vector<int>({1}));
    EXPECT_TRUE(p[2].occluded_by.empty());
    EXPECT_TRUE(p[3].occludes.empty() && p[3].occluded_by.empty());
    EXPECT_FALSE(p[0].pickable);
    EXPECT_FALSE(p[1].pickable);
    EXPECT_TRUE(p[2].pickable);
    EXPECT_TRUE(p[3].pickable);
    // The washer and the lone pin are seen exactly as they would be alone; the
    // box loses the part under the disc.
    EXPECT_DOUBLE_EQ(p[2].visible_fraction, 1.0);
    EXPECT_DOUBLE_EQ(p[3].visible_fraction, 1.0);
    EXPECT_LT(p[0].visible_fraction, 0.9);
    EXPECT_GT(p[0].visible_fraction, 0.3);
    EXPECT_LT(p[1].visible_fraction, 1.0);
}

// The rigid-body shapes are coarser than the rendered meshes, so dropped
// parts can interpenetrate: a washer's rim poking into a box's flank below
// its top edge (z 9..11.5 against the box's 12, 0.5 mm into it) lies inside
// the box there, not under it. A disc sunk 1 mm into the box it rests on
// still lies over it.
TEST_F(Stacks, APartPokingIntoAnothersSolidIsNotUnderIt) {
    Scene s = testing::emptyScene();
    s.parts.push_back({"box", pose(40.1, 50.1, 6.0)});       // x 20.1..60.1, z 0..12
    s.parts.push_back({"washer", pose(74.6, 50.1, 10.25)});  // rim to x 59.6
    s.parts.push_back({"disc", pose(40.1, 50.1, 13.5)});     // z 11..16
    const RenderResult out = render(s, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const auto& p = out.truth.parts;
    EXPECT_TRUE(p[0].occludes.empty());  // not the washer
    EXPECT_EQ(p[0].occluded_by, std::vector<int>({2}));
    EXPECT_TRUE(p[1].occluded_by.empty());
    EXPECT_TRUE(p[1].pickable);
    EXPECT_TRUE(p[2].pickable);

    // Searched from the box's top instead (no sinking allowed for), the rim
    // counts as under the box: the box's edge is over it in a band of cells.
    SensorParams anywhere = sensor;
    anywhere.max_sink_mm = 1000.0;
    const RenderResult old = render(s, library, anywhere, 1);
    ASSERT_TRUE(old.ok) << old.message;
    ASSERT_EQ(old.truth.parts[1].occluded_by, std::vector<int>({0}));
    EXPECT_GT(old.truth.parts[1].occluded_by_cells[0], 20);
    EXPECT_FALSE(old.truth.parts[1].pickable);
}

// Two discs side by side on the plate whose rims overlap by 1 mm (the
// rigid-body shapes are 24-sided against the mesh's 256): in the lens where
// they interpenetrate, a vertical ray from either disc's top starts inside
// the other and leaves it through its underside. Neither lies over the
// other; a part met only from inside is no part under the ray's part. The
// search that took the first face met counted each disc under the other in
// about half the lens.
TEST_F(Stacks, NeighboursWhoseRimsInterpenetrateLieOverNeither) {
    Scene s = testing::emptyScene();
    s.parts.push_back({"disc", pose(40.1, 50.1, 2.5)});     // 28 mm across, z 0..5
    s.parts.push_back({"disc", pose(67.1, 50.1, 2.5)});     // rims overlap at x 53.1..54.1
    s.parts.push_back({"washer", pose(70.1, 50.1, 6.25)});  // on the second disc, x 55.1..85.1
    const RenderResult out = render(s, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const auto& p = out.truth.parts;
    EXPECT_TRUE(p[0].occluded_by.empty());
    EXPECT_TRUE(p[0].occludes.empty());
    EXPECT_TRUE(p[0].pickable);
    EXPECT_TRUE(p[1].occludes.empty());
    EXPECT_EQ(p[1].occluded_by, std::vector<int>({2}));
    EXPECT_FALSE(p[1].pickable);
    EXPECT_TRUE(p[2].pickable);
}

TEST_F(Stacks, LabelMapNamesTheSurfaceOfEveryCell) {
    const RenderResult out = render(stackedScene(), library, sensor, 1);
    ASSERT_TRUE(out.ok);
    const Recording& rec = out.recording;
    auto cell = [&](double x, double y) {
        int r = 0;
        while (r + 1 < rec.rows && rec.row_info[r].y_mm < y) ++r;
        return out.truth.label(r, static_cast<int>(std::lround(x / 0.2)));
    };
    EXPECT_EQ(cell(25.1, 50.0), 0);  // box top, left of the disc
    EXPECT_EQ(cell(44.6, 50.1), 1);  // disc rim, outside the washer
    EXPECT_EQ(cell(60.1, 59.0), 2);  // washer ring
    EXPECT_EQ(cell(60.1, 50.1), 1);  // through the washer's hole onto the disc
    EXPECT_EQ(cell(90.0, 90.0), kLabelPlate);
    int valid_with_missing_label = 0;
    for (int r = 0; r < rec.rows; ++r) {
        for (int c = 0; c < rec.cols; ++c) {
            const bool valid = rec.raw[static_cast<std::size_t>(r) * rec.cols + c] != 0;
            valid_with_missing_label += valid == (out.truth.label(r, c) == kLabelMissing);
        }
    }
    EXPECT_EQ(valid_with_missing_label, 0);  // missing label <=> no data
}

TEST_F(Stacks, TruthRoundTripsThroughItsFiles) {
    const RenderResult out = render(stackedScene(), library, sensor, 9);
    ASSERT_TRUE(out.ok);
    const std::string dir = ::testing::TempDir() + "/truth_rt";
    saveTruth(out.truth, dir);
    const GroundTruth back = loadTruth(dir);
    EXPECT_EQ(back.labels, out.truth.labels);
    EXPECT_EQ(back.seed, 9u);
    ASSERT_EQ(back.parts.size(), out.truth.parts.size());
    for (std::size_t i = 0; i < back.parts.size(); ++i) {
        EXPECT_EQ(back.parts[i].name, out.truth.parts[i].name);
        EXPECT_TRUE(back.parts[i].T_world_part.isApprox(out.truth.parts[i].T_world_part, 1e-15));
        EXPECT_EQ(back.parts[i].occluded_by, out.truth.parts[i].occluded_by);
        EXPECT_EQ(back.parts[i].pickable, out.truth.parts[i].pickable);
        EXPECT_EQ(back.parts[i].visible_fraction, out.truth.parts[i].visible_fraction);
    }
    std::filesystem::remove(dir + "/labels.png");
    EXPECT_THROW(loadTruth(dir), FileError);
}

// The reference definition of alone_cells (truth.h): the cells the part gives
// alone on the plate under the same sensor, i.e. a render of a scene that
// holds only that part, counted cell by cell.
std::vector<int> bruteForceAloneCells(const Scene& scene, const PartLibrary& library,
                                      const SensorParams& sensor) {
    std::vector<int> out;
    for (const ScenePart& part : scene.parts) {
        Scene alone = scene;
        alone.parts = {part};
        const RenderResult r = render(alone, library, sensor, 1);
        EXPECT_TRUE(r.ok) << r.message;
        out.push_back(
            static_cast<int>(std::count(r.truth.labels.begin(), r.truth.labels.end(), 0)));
    }
    return out;
}

TEST_F(Stacks, AloneCellsEqualBruteForceAloneRendersOnAThreePartStack) {
    Scene s = stackedScene();
    s.parts.pop_back();  // box, disc on the box, washer on the disc
    const RenderResult out = render(s, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    const std::vector<int> expected = bruteForceAloneCells(s, library, sensor);
    ASSERT_EQ(out.truth.parts.size(), 3u);
    for (int k = 0; k < 3; ++k) {
        const PartTruth& t = out.truth.parts[k];
        EXPECT_GT(expected[k], 1000) << k;
        EXPECT_EQ(t.alone_cells, expected[k]) << "part " << k << " " << t.name;
        EXPECT_LE(t.visible_cells, t.alone_cells) << k;
        EXPECT_DOUBLE_EQ(t.visible_fraction, double(t.visible_cells) / expected[k]);
    }
    EXPECT_LT(out.truth.parts[0].visible_cells, expected[0]);  // the disc hides part of the box
}

// More parts than geometry-mask bits (31): parts share bits and the alone and
// below rays fall back to filters. Part 31 shares part 0's bit and stands on
// it; part 32 stands on part 1.
TEST_F(Stacks, AloneCellsAndOverRelationsHoldBeyondThirtyOneParts) {
    Scene s = testing::emptyScene();
    for (int k = 0; k < 31; ++k) {
        s.parts.push_back({"pin", pose(12.55 + 15.0 * (k % 6), 12.55 + 15.0 * (k / 6), 20.0)});
    }
    s.parts.push_back({"pin", pose(12.55, 12.55, 60.0)});  // standing on pin 0
    s.parts.push_back({"pin", pose(27.55, 12.55, 60.0)});  // standing on pin 1
    const RenderResult out = render(s, library, sensor, 1);
    ASSERT_TRUE(out.ok) << out.message;
    ASSERT_EQ(out.truth.parts.size(), 33u);
    EXPECT_EQ(out.truth.parts[31].occludes, std::vector<int>({0}));
    EXPECT_EQ(out.truth.parts[0].occluded_by, std::vector<int>({31}));
    EXPECT_EQ(out.truth.parts[32].occludes, std::vector<int>({1}));
    EXPECT_EQ(out.truth.parts[1].occluded_by, std::vector<int>({32}));
    for (int k = 2; k < 31; ++k) EXPECT_TRUE(out.truth.parts[k].occluded_by.empty()) << k;
    const std::vector<int> expected = bruteForceAloneCells(s, library, sensor);
    for (int k = 0; k < 33; ++k) {
        const PartTruth& t = out.truth.parts[k];
        EXPECT_EQ(t.alone_cells, expected[k]) << "part " << k << " " << t.name;
        EXPECT_LE(t.visible_cells, t.alone_cells) << k;
        EXPECT_GT(t.alone_cells, 1000) << k;
    }
    // The pins standing on pins 0 and 1 cover their tops entirely.
    EXPECT_EQ(out.truth.parts[0].visible_cells, 0);
    EXPECT_EQ(out.truth.parts[1].visible_cells, 0);
}

}  // namespace
}  // namespace pickcell::sim
