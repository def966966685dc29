// Templates of simulated parts (app/cell/part_templates.h): one face per rest
// up to the part's symmetries, and each face scanned at several yaws unless a
// vertical symmetry makes them the same view.
#include "app/cell/part_templates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "matching/matching_params.h"
#include "sim/sensor.h"

namespace pickcell {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct PartTemplatesTest : ::testing::Test {
    static void SetUpTestSuite() {
        sensor_ = new sim::SensorParams();
        plate_ = new PlateFit(simulatedPlate(*sensor_, PlateParams{}, 1));
    }
    static void TearDownTestSuite() {
        delete sensor_;
        delete plate_;
    }
    static PartTemplatesResult templatesOf(const std::string& name, const FaceSearchParams& f) {
        return partTemplates(sim::PartLibrary::standard().at(name), *sensor_, plate_->model,
                             SegmentationParams{}, f, 1);
    }
    static sim::SensorParams* sensor_;
    static PlateFit* plate_;
};
sim::SensorParams* PartTemplatesTest::sensor_ = nullptr;
PlateFit* PartTemplatesTest::plate_ = nullptr;

// World "up" in the part frame of a rest pose.
Eigen::Vector3d upInPart(const Eigen::Isometry3d& T_world_part) {
    return T_world_part.linear().transpose() * Eigen::Vector3d::UnitZ();
}

// The knob (continuous symmetry about its axis) lying on its side shows the
// same surface whatever its roll: one face, not one per roll, so the upright
// knob is among the faces kept. Upright, every yaw is the same view: one
// template; on its side, one per yaw.
TEST_F(PartTemplatesTest, AKnobHasOneSideFaceAndAnUprightFace) {
    ASSERT_TRUE(plate_->ok) << plate_->message;
    FaceSearchParams f;
    const PartTemplatesResult r = templatesOf("knob", f);
    ASSERT_TRUE(r.ok) << r.message;
    int upright = 0, side = 0;
    for (const PartTemplate& t : r.templates) {
        const double axis_up = upInPart(t.entry.tmpl.T_template_model).z();  // knob axis: part z
        if (axis_up > std::cos(10 * kDeg)) {
            ++upright;
            EXPECT_EQ(t.entry.tmpl.symmetry.kind, Symmetry::Kind::kContinuous);
        } else {
            ++side;
        }
    }
    EXPECT_EQ(upright, 1);
    EXPECT_EQ(side, f.yaws_per_face);
    // Each face's templates are one rest turned about the vertical.
    for (const PartTemplate& t : r.templates) {
        for (const PartTemplate& u : r.templates) {
            if (t.entry.face != u.entry.face) continue;
            EXPECT_NEAR(upInPart(t.entry.tmpl.T_template_model).z(),
                        upInPart(u.entry.tmpl.T_template_model).z(), 1e-9);
            EXPECT_LT((t.entry.tmpl.T_template_model.translation() -
                       u.entry.tmpl.T_template_model.translation())
                          .norm(),
                      1e-9);
        }
    }
}

// An L bracket has no symmetry: each face at yaws_per_face yaws, 360 / n
// apart, and no two faces with the same "up".
TEST_F(PartTemplatesTest, AnAsymmetricPartIsScannedAtEveryYaw) {
    FaceSearchParams f;
    f.yaws_per_face = 4;
    const PartTemplatesResult r = templatesOf("l_bracket", f);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_FALSE(r.templates.empty());
    ASSERT_EQ(r.templates.size() % 4, 0u);
    for (std::size_t k = 0; k < r.templates.size(); k += 4) {
        const Eigen::Matrix3d R0 = r.templates[k].entry.tmpl.T_template_model.linear();
        for (int j = 1; j < 4; ++j) {
            const Eigen::Matrix3d Rj = r.templates[k + j].entry.tmpl.T_template_model.linear();
            const Eigen::AngleAxisd turn(Rj * R0.transpose());
            EXPECT_NEAR(std::abs(turn.axis().z()), 1.0, 1e-6);
            EXPECT_NEAR(turn.angle(), std::min(j, 4 - j) * 90 * kDeg, 1e-6);
            EXPECT_EQ(r.templates[k + j].entry.face, r.templates[k].entry.face);
        }
        for (std::size_t m = k + 4; m < r.templates.size(); m += 4) {
            EXPECT_LT(upInPart(r.templates[k].entry.tmpl.T_template_model)
                          .dot(upInPart(r.templates[m].entry.tmpl.T_template_model)),
                      std::cos(f.same_face_deg * kDeg));
        }
    }
    f.yaws_per_face = 1;
    EXPECT_EQ(templatesOf("l_bracket", f).templates.size(), r.templates.size() / 4);
}

// A disc on its rim (its axis horizontal: it rolls) is seen in fewer than a
// tenth of the drops: no template at the default shares, though faces of
// other parts are kept down to 3 %; with rolling faces held to 3 % too it
// is one. Every disc template rests flat (its axis up) by default.
TEST_F(PartTemplatesTest, ARareRollingFaceIsNoTemplate) {
    const sim::PartLibrary library = sim::PartLibrary::standard();
    const sim::PartModel& disc = library.at("disc");
    const auto continuous = std::find_if(
        disc.symmetries.begin(), disc.symmetries.end(),
        [](const sim::Symmetry& s) { return s.kind == sim::Symmetry::Kind::kContinuous; });
    ASSERT_NE(continuous, disc.symmetries.end());
    const Eigen::Vector3d axis = continuous->axis.normalized();
    auto rolling = [&](const PartTemplate& t) {
        return std::abs(upInPart(t.entry.tmpl.T_template_model).dot(axis)) < 0.5;
    };
    FaceSearchParams f;
    const PartTemplatesResult r = templatesOf("disc", f);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_FALSE(r.templates.empty());
    for (const PartTemplate& t : r.templates) EXPECT_FALSE(rolling(t)) << t.entry.face;
    f.min_rolling_face_share = f.min_face_share;
    const PartTemplatesResult all = templatesOf("disc", f);
    ASSERT_TRUE(all.ok) << all.message;
    EXPECT_TRUE(std::any_of(all.templates.begin(), all.templates.end(), rolling)) << all.message;
}

// The matcher's model of a part's own shadows (matching.shadow_*) is the
// simulated camera's geometry: the defaults must agree, or every scene
// the simulator renders would be judged with another sensor's shadows.
TEST(SimulatedSensor, TheMatchersShadowDefaultsAreTheSimulatedCamerasGeometry) {
    const sim::SensorParams sensor;
    const MatchingParams matching;
    EXPECT_EQ(matching.shadow_camera_angle_deg, sensor.triangulation_angle_deg);
    EXPECT_EQ(matching.shadow_camera_side, "+y");  // sim/sensor.h: looking down from +y
    EXPECT_GT(sensor.y_spacing_mm, 0.0);            // rows run towards +y
    EXPECT_EQ(matching.shadow_laser_x_mm, sensor.laser_x_mm);
    EXPECT_EQ(matching.shadow_laser_height_mm, sensor.laser_height_mm);
}

}  // namespace
}  // namespace pickcell
