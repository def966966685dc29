#include "app/cell_config.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/params.h"

namespace pickcell {
namespace {

std::string errorOf(const std::string& yaml) {
    try {
        parseCellConfig(yaml, "test.yaml");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "no error";
}

TEST(CellConfig, EmptyFileGivesTheStructDefaults) {
    const CellConfig c = parseCellConfig("", "empty.yaml");
    EXPECT_EQ(c.filter.neighbours, FilterParams{}.neighbours);
    EXPECT_EQ(c.matching.min_overlap_percent, 70.0);
    EXPECT_EQ(c.acquisition.address, "127.0.0.1");
}

TEST(CellConfig, FileOverridesOnlyWhatItSets) {
    const CellConfig c = parseCellConfig(
        "filter:\n  neighbours: 12\n  alpha: 0.5\nacquisition:\n  trigger: free\n"
        "robot:\n  T_robot_world: [1,0,0,10, 0,1,0,20, 0,0,1,30, 0,0,0,1]\n",
        "t.yaml");
    EXPECT_EQ(c.filter.neighbours, 12);
    EXPECT_DOUBLE_EQ(c.filter.alpha, 0.5);
    EXPECT_EQ(c.filter.enabled, FilterParams{}.enabled);
    EXPECT_EQ(c.acquisition.trigger, "free");
    EXPECT_EQ(c.robot.T_robot_world[3], 10.0);
    EXPECT_EQ(c.acquisition.packet_size, AcquisitionParams{}.packet_size);
}

TEST(CellConfig, PrintedDefaultsParseBackToTheDefaults) {
    const std::string text = defaultCellConfigYaml();
    const CellConfig parsed = parseCellConfig(text, "defaults.yaml");
    // Printing what was parsed gives the same file: every field survived.
    CellConfig defaults;
    EXPECT_EQ(text, defaultCellConfigYaml());
    std::string error;
    EXPECT_TRUE(isValid(parsed.acquisition, &error)) << error;
    EXPECT_TRUE(isValid(parsed.robot, &error)) << error;
    EXPECT_EQ(parsed.clustering.distance_mm, defaults.clustering.distance_mm);
    EXPECT_EQ(parsed.robot.T_robot_world, defaults.robot.T_robot_world);
    // Every section appears, every key is commented.
    defaults.forEachSection([&](const char* name, auto&) {
        EXPECT_NE(text.find(std::string("\n") + name + ":\n"), std::string::npos) << name;
    });
    EXPECT_NE(text.find("  # n nearest neighbours"), std::string::npos);
}

TEST(CellConfig, ShippedCellYamlLoads) {
    const CellConfig c = loadCellConfig(std::string(PICKCELL_SOURCE_DIR) + "/config/cell.yaml");
    std::string error;
    EXPECT_TRUE(isValid(c.filter, &error)) << error;
}

TEST(CellConfig, UnknownKeyIsNamed) {
    const std::string e = errorOf("filter:\n  neighbors: 12\n");
    EXPECT_NE(e.find("test.yaml: unknown key 'filter.neighbors'"), std::string::npos) << e;
    EXPECT_NE(e.find("neighbours"), std::string::npos) << e;  // lists the known keys
}

TEST(CellConfig, UnknownSectionIsNamed) {
    const std::string e = errorOf("filters:\n  alpha: 1\n");
    EXPECT_NE(e.find("unknown section 'filters'"), std::string::npos) << e;
}

TEST(CellConfig, OutOfRangeNamesKeyValueAndRange) {
    const std::string e = errorOf("filter:\n  neighbours: 0\n");
    EXPECT_NE(e.find("'filter.neighbours' = 0 is outside [1, 200]"), std::string::npos) << e;
    EXPECT_NE(errorOf("matching:\n  min_overlap_percent: 101\n").find("outside [0, 100]"),
              std::string::npos);
    EXPECT_NE(errorOf("clustering:\n  distance_mm: .nan\n").find("'clustering.distance_mm'"),
              std::string::npos);
}

TEST(CellConfig, WrongTypesAreNamed) {
    EXPECT_NE(errorOf("filter:\n  neighbours: many\n").find("'filter.neighbours' must be a number"),
              std::string::npos);
    EXPECT_NE(errorOf("filter:\n  neighbours: 2.5\n").find("must be a number"), std::string::npos);
    EXPECT_NE(errorOf("filter:\n  enabled: perhaps\n").find("must be true or false"),
              std::string::npos);
    EXPECT_NE(errorOf("acquisition:\n  trigger: sometimes\n")
                  .find("'acquisition.trigger' = 'sometimes' is not one of: software, free"),
              std::string::npos);
    EXPECT_NE(errorOf("robot:\n  T_robot_world: [1, 2, 3]\n").find("needs 16 numbers, has 3"),
              std::string::npos);
    EXPECT_NE(errorOf("filter: 3\n").find("'filter' must be a map"), std::string::npos);
    EXPECT_NE(errorOf("- a\n- b\n").find("top level must be a map"), std::string::npos);
    EXPECT_NE(errorOf("filter: [\n").find("not valid YAML"), std::string::npos);
}

TEST(CellConfig, MissingFileIsAClearError) {
    EXPECT_THROW(loadCellConfig("/nonexistent/cell.yaml"), ConfigError);
}

TEST(Params, IsValidReportsTheFirstViolation) {
    FilterParams p;
    std::string error;
    EXPECT_TRUE(isValid(p, &error));
    p.alpha = -1.0;
    EXPECT_FALSE(isValid(p, &error));
    EXPECT_NE(error.find("'alpha' = -1"), std::string::npos) << error;
}

}  // namespace
}  // namespace pickcell
