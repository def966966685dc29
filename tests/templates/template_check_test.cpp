// `template check`: a database with two parts that look alike is flagged, a
// database of distinct parts is not.
#include "app/cell/template_check.h"

#include <gtest/gtest.h>

#include <set>

#include "templates/template_db.h"
#include "tests/matching/part_scenes.h"
#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

using test::Part;

std::vector<Template> templatesOf(const std::vector<std::pair<std::string, Part>>& parts) {
    std::vector<Template> out;
    const test::Sensor sensor;
    for (std::size_t k = 0; k < parts.size(); ++k) {
        Template t = test::makeTemplate(parts[k].second, static_cast<int>(k + 1), sensor,
                                        static_cast<uint32_t>(100 + k));
        t.part = parts[k].first;
        out.push_back(t);
    }
    return out;
}

const std::vector<std::pair<std::string, Part>> kDistinct = {{"box", test::box(40, 20, 10)},
                                                             {"cylinder", test::cylinder(12, 6)},
                                                             {"l_shape", test::lShape()},
                                                             {"wedge", test::wedge()}};

TEST(TemplateCheck, DistinctPartsAreNotFlagged) {
    const TemplateCheckResult r = checkTemplates(templatesOf(kDistinct), {}, {});
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.ambiguous_pairs, 0) << r.message;
    EXPECT_EQ(r.weak_templates, 0) << r.message;
    ASSERT_EQ(r.self.size(), 4u);
    ASSERT_EQ(r.pairs.size(), 12u);
    for (const TemplatePairCheck& s : r.self) {  // every template finds itself
        EXPECT_GT(s.overlap_percent, 95.0) << s.scene;
        EXPECT_LT(s.error_mm, 0.05) << s.scene;
    }
}

TEST(TemplateCheck, NearlyIdenticalPartsAreFlagged) {
    std::vector<std::pair<std::string, Part>> parts = kDistinct;
    parts.push_back({"box_b", test::box(40, 20, 10.15)});        // 0.15 mm taller: a twin of "box"
    parts.push_back({"cylinder_again", test::cylinder(12, 6)});  // the same part, another name
    const TemplateCheckResult r = checkTemplates(templatesOf(parts), {}, {});
    ASSERT_TRUE(r.ok) << r.message;
    std::set<std::pair<int, int>> flagged;
    for (const TemplatePairCheck& c : r.pairs) {
        if (c.ambiguous)
            flagged.insert({std::min(c.scene, c.aligned), std::max(c.scene, c.aligned)});
    }
    EXPECT_EQ(flagged, (std::set<std::pair<int, int>>{{0, 4}, {1, 5}})) << r.message;
}

class TemplateCheckCli : public testing::TempDirTest {};

TEST_F(TemplateCheckCli, ExitCodeSaysWhetherTheDatabaseIsAmbiguous) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(path("db"));
    for (const Template& t : templatesOf({kDistinct[0], kDistinct[1]})) {
        TemplateEntry e;
        e.tmpl = t;
        db.add(e);
    }
    const testing::PickcellRun good = testing::runPickcell("template check --db " + path("db"));
    EXPECT_EQ(good.exit_code, 0) << good.output;
    EXPECT_NE(good.output.find("0 ambiguous pairs"), std::string::npos) << good.output;

    TemplateEntry twin;
    twin.tmpl = templatesOf({{"box_b", test::box(40, 20, 10.15)}}).front();
    db.add(twin);
    const testing::PickcellRun bad = testing::runPickcell("template check --db " + path("db"));
    EXPECT_EQ(bad.exit_code, 1) << bad.output;
    EXPECT_NE(bad.output.find("AMBIGUOUS"), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find("2 ambiguous pairs"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace pickcell
