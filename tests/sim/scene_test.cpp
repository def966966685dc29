// Scene files: round trip bit for bit and clear errors on bad files.
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "sim_fixture.h"

namespace pickcell::sim {
namespace {

class SceneFiles : public ::testing::Test {
  protected:
    std::string write(const std::string& name, const std::string& text) {
        const std::string path = ::testing::TempDir() + "/" + name;
        std::ofstream(path) << text;
        return path;
    }
    // The error message of loading `text`, or "" if it loaded.
    std::string errorOf(const std::string& text) {
        try {
            loadScene(write("bad.yaml", text));
        } catch (const FileError& e) {
            EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos);
            return e.what();
        }
        return "";
    }
};

TEST_F(SceneFiles, RoundTripIsExact) {
    Scene s = testing::emptyScene();
    s.seed = 1234567890123ull;
    s.plate.T_world_plate = platePose({50.5, 49.25}, 0.01, -0.003);
    s.plate.bin.enabled = true;
    s.plate.bin.wall_height_mm = 31.5;
    s.parts.push_back({"box", testing::pose(10.123456789, 20.987654321, 6, 33.3, 71.7)});
    s.parts.push_back({"hex_nut", testing::pose(-1.0 / 3, 2.0 / 7, 5, -120, 1e-9)});
    s.mesh_files["v2d"] = "/some/where/V2D63xModel.ply";
    const std::string path = ::testing::TempDir() + "/scene.yaml";
    saveScene(s, path);
    const Scene back = loadScene(path);
    EXPECT_EQ(back.seed, s.seed);
    ASSERT_EQ(back.parts.size(), 2u);
    for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(back.parts[i].name, s.parts[i].name);
        EXPECT_EQ(back.parts[i].T_world_part.matrix(), s.parts[i].T_world_part.matrix());
    }
    EXPECT_EQ(back.plate.T_world_plate.matrix(), s.plate.T_world_plate.matrix());
    EXPECT_TRUE(back.plate.bin.enabled);
    EXPECT_EQ(back.plate.bin.wall_height_mm, 31.5);
    EXPECT_EQ(back.mesh_files, s.mesh_files);
    EXPECT_EQ(sceneToYaml(back), sceneToYaml(s));
}

TEST_F(SceneFiles, BadFilesNameTheProblem) {
    const std::string head =
        "format: pickcell-scene\nformat_version: 1\nseed: 1\n"
        "plate: {size_x_mm: 100, size_y_mm: 100, T_world_plate: [1,0,0,0, 0,1,0,0, 0,0,1,0, "
        "0,0,0,1]}\n";
    EXPECT_EQ(errorOf(head + "parts: []\n"), "");
    EXPECT_NE(errorOf("format: something-else\n").find("not a pickcell scene"), std::string::npos);
    EXPECT_NE(errorOf("parts: [unclosed\n").find("not valid YAML"), std::string::npos);
    EXPECT_NE(errorOf(head).find("'parts'"), std::string::npos);
    EXPECT_NE(errorOf(head + "parts:\n  - {T_world_part: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n")
                  .find("'name'"),
              std::string::npos);
    EXPECT_NE(
        errorOf(head + "parts:\n  - {name: box, T_world_part: [1, 2, 3]}\n").find("16 numbers"),
        std::string::npos);
    EXPECT_NE(
        errorOf(head +
                "parts:\n  - {name: box, T_world_part: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n")
            .find("not a rigid transform"),
        std::string::npos);
    EXPECT_NE(
        errorOf(head +
                "parts:\n  - {name: box, T_world_part: [a,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}\n")
            .find("wrong type"),
        std::string::npos);
    EXPECT_NE(errorOf("format: pickcell-scene\nformat_version: 2\n").find("format_version"),
              std::string::npos);
    EXPECT_THROW(loadScene(::testing::TempDir() + "/does_not_exist.yaml"), FileError);
}

}  // namespace
}  // namespace pickcell::sim
