#include "templates/template_db.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/error.h"
#include "tests/temp_dir_test.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

Template washer() {
    Template t;
    t.part = "washer";
    t.map = RangeMap(20, 30);
    for (int r = 0; r < 20; ++r) {
        for (int c = 0; c < 30; ++c) {
            if ((r - 10) * (r - 10) + (c - 15) * (c - 15) < 64) {
                t.map.at(r, c) = {0.1f * c + 0.013f, 0.1f * r, 2.0f + 0.001f * r * c};
            }
        }
    }
    t.map.grid = {0.0, 0.1, 0.0, 0.1};
    t.symmetry = *parseSymmetry("continuous:z", Eigen::Vector3d(1.5, 1.0, 0.0));
    t.grasps.push_back(*parseGrasp("1.5,1,2,180,0,90"));
    t.min_overlap_percent = 80.0;
    return t;
}

class Database : public testing::TempDirTest {
  protected:
    Database() : TempDirTest(false) {}
    std::string openError() {
        try {
            TemplateDatabase::open(dir_);
        } catch (const FileError& e) {
            return e.what();
        }
        return "no error";
    }
};

TEST_F(Database, AddAndReopenKeepsEverything) {
    {
        TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
        TemplateEntry e;
        e.tmpl = washer();
        e.face = "top";
        e.source = "scans/washer";
        e.tmpl.T_template_model = *parseGrasp("10,20,3,0,40,45");
        EXPECT_EQ(db.add(e), 1);
        e.tmpl.part = "hex nut";
        e.tmpl.grasps.clear();
        e.tmpl.symmetry = *parseSymmetry("c6:z");
        EXPECT_EQ(db.add(e), 2);
    }
    const TemplateDatabase db = TemplateDatabase::open(dir_);
    ASSERT_EQ(db.entries().size(), 2u);
    const TemplateEntry& a = db.entries()[0];
    const Template original = washer();
    EXPECT_EQ(a.tmpl.part, "washer");
    EXPECT_EQ(a.face, "top");
    EXPECT_EQ(a.file, "washer-1.pcd");
    ASSERT_EQ(a.tmpl.map.rows(), 20);
    for (std::size_t i = 0; i < original.map.size(); ++i) {
        ASSERT_EQ(a.tmpl.map[i].valid(), original.map[i].valid());
        if (original.map[i].valid()) {
            ASSERT_EQ(a.tmpl.map[i].z, original.map[i].z);  // lossless
        }
    }
    EXPECT_DOUBLE_EQ(a.tmpl.map.grid.x_spacing_mm, 0.1);
    EXPECT_EQ(toString(a.tmpl.symmetry), "continuous:z");
    EXPECT_TRUE(a.tmpl.symmetry.point.isApprox(Eigen::Vector3d(1.5, 1.0, 0.0)));
    ASSERT_EQ(a.tmpl.grasps.size(), 1u);
    EXPECT_TRUE(a.tmpl.grasps[0].isApprox(original.grasps[0], 1e-9));
    EXPECT_EQ(a.tmpl.min_overlap_percent, 80.0);
    EXPECT_TRUE(a.tmpl.T_template_model.isApprox(*parseGrasp("10,20,3,0,40,45"), 1e-12));
    EXPECT_EQ(db.entries()[1].file, "hex_nut-2.pcd");
    EXPECT_EQ(db.templates()[1].symmetry.order, 6);
}

TEST_F(Database, RemoveForgetsTheEntryAndItsFile) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
    TemplateEntry e;
    e.tmpl = washer();
    db.add(e);
    db.add(e);
    db.remove(1);
    EXPECT_THROW(db.remove(1), Error);
    EXPECT_FALSE(fs::exists(fs::path(dir_) / "washer-1.pcd"));
    const TemplateDatabase again = TemplateDatabase::open(dir_);
    ASSERT_EQ(again.entries().size(), 1u);
    EXPECT_EQ(again.entries()[0].tmpl.id, 2);
}

TEST_F(Database, CorruptTemplateFileIsNamed) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
    TemplateEntry e;
    e.tmpl = washer();
    db.add(e);
    std::string bytes = read("washer-1.pcd");
    bytes[bytes.size() - 3] ^= 0x55;
    write("washer-1.pcd", bytes);
    const std::string err = openError();
    EXPECT_NE(err.find("entry 1 (id 1): file 'washer-1.pcd' does not match its checksum"),
              std::string::npos)
        << err;
}

// A model template's silhouette and body travel in files of their own,
// checked like the cut.
TEST_F(Database, SilhouetteAndBodyRoundTripAndAreChecked) {
    TemplateEntry e;
    e.tmpl = washer();
    for (int k = 0; k < 50; ++k) e.tmpl.silhouette.emplace_back(0.1f * k, 0.25f, 3.0f + 0.01f * k);
    for (int k = 0; k < 30; ++k) e.tmpl.body.emplace_back(0.2f * k, 0.5f, 0.01f * k);
    {
        TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
        db.add(e);
        TemplateEntry scanned;
        scanned.tmpl = washer();
        db.add(scanned);
    }
    {
        const TemplateDatabase db = TemplateDatabase::open(dir_);
        ASSERT_EQ(db.entries().size(), 2u);
        EXPECT_EQ(db.entries()[0].silhouette_file, "washer-1-silhouette.pcd");
        EXPECT_EQ(db.entries()[0].tmpl.silhouette, e.tmpl.silhouette);  // lossless
        EXPECT_EQ(db.entries()[0].body_file, "washer-1-body.pcd");
        EXPECT_EQ(db.entries()[0].tmpl.body, e.tmpl.body);
        EXPECT_TRUE(db.entries()[1].silhouette_file.empty());
        EXPECT_TRUE(db.entries()[1].tmpl.silhouette.empty());
        EXPECT_TRUE(db.entries()[1].body_file.empty());
        EXPECT_TRUE(db.entries()[1].tmpl.body.empty());
    }
    for (const std::string file : {"washer-1-silhouette.pcd", "washer-1-body.pcd"}) {
        const std::string good = read(file);
        std::string bytes = good;
        bytes[bytes.size() - 5] ^= 0x55;
        write(file, bytes);
        const std::string err = openError();
        EXPECT_NE(err.find("file '" + file + "' does not match its checksum"), std::string::npos)
            << err;
        write(file, good);
    }
    fs::remove_all(dir_);
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
    db.add(e);
    db.remove(1);
    EXPECT_FALSE(fs::exists(dir_ / "washer-1-silhouette.pcd"));
    EXPECT_FALSE(fs::exists(dir_ / "washer-1-body.pcd"));
}

TEST_F(Database, HalfWrittenDatabaseIsRefusedAndThePreviousStateSurvives) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
    TemplateEntry e;
    e.tmpl = washer();
    db.add(e);
    const std::string good = read("templates.yaml");
    // A crash while writing the index leaves only a temporary file beside it.
    write("templates.yaml.tmp-999", good.substr(0, good.size() / 2));
    EXPECT_EQ(TemplateDatabase::open(dir_).entries().size(), 1u);
    // A truncated index itself (written by something else) is refused, never half-read.
    write("templates.yaml", good.substr(0, good.find("checksum")));
    EXPECT_NE(openError().find("templates.yaml"), std::string::npos);
}

TEST_F(Database, BadEntriesAreNamed) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir_);
    TemplateEntry e;
    e.tmpl = washer();
    db.add(e);
    const std::string good = read("templates.yaml");
    write("templates.yaml", std::regex_replace(good, std::regex("continuous:z"), "spiral"));
    EXPECT_NE(openError().find("entry 1 (id 1): 'symmetry' must be"), std::string::npos);
    write("templates.yaml",
          std::regex_replace(good, std::regex("file: washer-1.pcd"), "file: ../../etc/passwd"));
    EXPECT_NE(openError().find("plain file name"), std::string::npos);
    write("templates.yaml",
          std::regex_replace(good, std::regex("(grasps:\n +- )[^\n]+"), "$011,2,3,4,5"));
    EXPECT_NE(openError().find("is not x,y,z,roll,pitch,yaw"), std::string::npos);
    fs::remove(fs::path(dir_) / "washer-1.pcd");
    write("templates.yaml", good);
    EXPECT_NE(openError().find("file 'washer-1.pcd' is missing"), std::string::npos);
    write("templates.yaml", "format: something-else\n");
    EXPECT_NE(openError().find("not a pickcell template index"), std::string::npos);
    fs::remove(fs::path(dir_) / "templates.yaml");
    EXPECT_NE(openError().find("no templates.yaml"), std::string::npos);
}

TEST(Grasp, ParseAndFormatRoundTrip) {
    const auto T = parseGrasp("10, -2.5, 3, 30, -20, 110");
    ASSERT_TRUE(T);
    EXPECT_TRUE(parseGrasp(formatGrasp(*T))->isApprox(*T, 1e-9));
    EXPECT_NEAR(T->translation().y(), -2.5, 1e-12);
    EXPECT_FALSE(parseGrasp("1,2,3,4,5"));
    EXPECT_FALSE(parseGrasp("1,2,3,4,5,x"));
    EXPECT_FALSE(parseGrasp("1,2,3,4,5,6,7"));
    EXPECT_FALSE(parseGrasp("1,2,3,4,5,nan"));
}

}  // namespace
}  // namespace pickcell
