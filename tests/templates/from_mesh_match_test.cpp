// Templates made from a CAD mesh (`template from-mesh`) find that part in
// simulated scans of it: a wedge (no symmetry about any vertical axis), two
// copies at rest on its most frequent stable face, at other places and yaws
// than the template was made at. (A stepped part, like the step gauge, falls
// apart into one cluster per step, and the matcher does not yet join them;
// the V2D63x housing of ../shared/data is too large for the simulated field.)
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "templates/template_db.h"
#include "tests/run_pickcell.h"
#include "tests/temp_dir_test.h"

namespace pickcell {
namespace {

class FromMeshMatch : public testing::TempDirTest {};

// A 40 x 25 mm wedge rising from 4 to 12 mm along x, as ASCII STL (outward
// normals, counter-clockwise seen from outside).
std::string wedgeStl() {
    const double v[8][3] = {{0, 0, 0}, {40, 0, 0},  {40, 25, 0},  {0, 25, 0},
                            {0, 0, 4}, {40, 0, 12}, {40, 25, 12}, {0, 25, 4}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
    std::ostringstream s;
    s << "solid wedge\n";
    for (const auto& f : faces) {
        for (const auto& tri : {std::array<int, 3>{f[0], f[1], f[2]}, {f[0], f[2], f[3]}}) {
            s << " facet normal 0 0 0\n  outer loop\n";
            for (int i : tri)
                s << "   vertex " << v[i][0] << " " << v[i][1] << " " << v[i][2] << "\n";
            s << "  endloop\n endfacet\n";
        }
    }
    s << "endsolid wedge\n";
    return s.str();
}

std::string matrixText(const Eigen::Isometry3d& T) {
    std::ostringstream s;
    s.precision(17);
    s << "[";
    for (int i = 0; i < 16; ++i) s << (i ? ", " : "") << T.matrix()(i / 4, i % 4);
    s << "]";
    return s.str();
}

TEST_F(FromMeshMatch, TemplatesOfAMeshFindItInSimulatedScans) {
    write("wedge.stl", wedgeStl());
    const std::string kMesh = path("wedge.stl");
    const auto mesh = testing::runPickcell("template from-mesh --db " + path("db") +
                                           " --part wedge --mesh " + kMesh);
    ASSERT_EQ(mesh.exit_code, 0) << mesh.output;
    const TemplateDatabase db = TemplateDatabase::open(path("db"));
    ASSERT_FALSE(db.entries().empty());
    // The wedge has no symmetry: every face was scanned at the 4 default yaws;
    // --yaws 1 gives one scan per face.
    EXPECT_EQ(db.entries().size() % 4, 0u);
    const auto one = testing::runPickcell("template from-mesh --db " + path("db1") +
                                          " --part wedge --yaws 1 --mesh " + kMesh);
    ASSERT_EQ(one.exit_code, 0) << one.output;
    EXPECT_EQ(TemplateDatabase::open(path("db1")).entries().size(), db.entries().size() / 4);
    // The most frequent face's rest pose, moved on the plate and turned about
    // the vertical through the part: still a pose the part rests in.
    const Eigen::Isometry3d T_rest = db.entries().front().tmpl.T_template_model;
    const Eigen::Vector3d c0(T_rest.translation().x(), T_rest.translation().y(), 0.0);
    std::vector<Eigen::Isometry3d> truth;
    for (const auto& [x, y, yaw_deg] :
         {std::tuple{52.0, 55.0, 25.0}, std::tuple{140.0, 138.0, -65.0}}) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translate(Eigen::Vector3d(x, y, 0.0));
        T.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
        T.translate(-c0);
        truth.push_back(T * T_rest);
    }
    std::ofstream(path("scene.yaml"))
        << "format: pickcell-scene\nformat_version: 1\nseed: 0\n"
        << "plate:\n  size_x_mm: 260\n  size_y_mm: 260\n"
        << "  T_world_plate: [1, 0, 0, 96, 0, 1, 0, 96, 0, 0, 1, 0, "
           "0, 0, 0, 1]\n"
        << "mesh_files:\n  wedge: " << kMesh << "\nparts:\n"
        << "  - name: wedge\n    T_world_part: " << matrixText(truth[0])
        << "\n  - name: wedge\n    T_world_part: " << matrixText(truth[1]) << "\n";
    ASSERT_EQ(
        testing::runPickcell("sim render --parts 0 --seed 1 --out " + path("empty")).exit_code, 0);
    ASSERT_EQ(testing::runPickcell("calibrate plate --scan " + path("empty") + " --out " +
                                   path("plate.yaml"))
                  .exit_code,
              0);
    const auto render =
        testing::runPickcell("sim render --scene " + path("scene.yaml") + " --out " + path("scan"));
    ASSERT_EQ(render.exit_code, 0) << render.output;
    const auto cycle =
        testing::runPickcell("cycle --templates " + path("db") + " --plate " + path("plate.yaml") +
                             " --replay " + path("scan") + " --out " + path("res"));
    ASSERT_EQ(cycle.exit_code, 0) << cycle.output;
    const nlohmann::json result = nlohmann::json::parse(read("res/result.json"));
    ASSERT_EQ(result["picks"].size(), 2u) << cycle.output << result["clusters"].dump(1);
    for (const nlohmann::json& pick : result["picks"]) {
        EXPECT_EQ(pick["part"], "wedge");
        Eigen::Matrix4d M;
        for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = pick["T_world_part"]["matrix"][i];
        // The nearer true copy; the accuracy of the matching issue: 1 mm, 2 deg.
        const Eigen::Isometry3d found(M);
        const Eigen::Isometry3d& T = (found.translation() - truth[0].translation()).norm() <
                                             (found.translation() - truth[1].translation()).norm()
                                         ? truth[0]
                                         : truth[1];
        EXPECT_LT((found.translation() - T.translation()).norm(), 1.0) << cycle.output;
        EXPECT_LT(
            Eigen::AngleAxisd(found.rotation().transpose() * T.rotation()).angle() * 180.0 / M_PI,
            2.0)
            << cycle.output;
    }
}

}  // namespace
}  // namespace pickcell
