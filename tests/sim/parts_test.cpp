// The part library: closed outward meshes of the stated size, and mesh files.
#include "sim/parts.h"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.h"

namespace pickcell::sim {
namespace {

class EveryPart : public ::testing::TestWithParam<std::string> {};

// Closed and outward: the divergence-theorem volume is positive and matches
// the analytic volume; every edge is shared by exactly two triangles in
// opposite directions (checked by summing directed edges).
TEST_P(EveryPart, IsAClosedOutwardSolidOfPartSize) {
    const PartModel part = PartLibrary::standard().at(GetParam());
    EXPECT_EQ(part.name, GetParam());
    const Eigen::AlignedBox3f box = bounds(part.mesh);
    const Eigen::Vector3f size = box.sizes();
    EXPECT_GE(size.maxCoeff(), 15.0f);
    EXPECT_LE(size.maxCoeff(), 60.0f);
    EXPECT_LT(box.center().norm(), 1e-4f);  // frame P at the bounding box centre
    EXPECT_GT(volume(part.mesh), 0.0);
    std::map<std::array<float, 6>, int> edges;  // directed edge (a, b) -> +1, (b, a) -> -1
    for (const auto& t : part.mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3f a = part.mesh.vertices[t[k]],
                                  b = part.mesh.vertices[t[(k + 1) % 3]];
            if (a == b) continue;  // degenerate edge at a pole of revolution
            ++edges[{a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}];
            --edges[{b.x(), b.y(), b.z(), a.x(), a.y(), a.z()}];
        }
    }
    for (const auto& [e, n] : edges) ASSERT_EQ(n, 0) << "an edge is not shared in reverse";
    EXPECT_FALSE(part.convex_pieces.empty());
}

INSTANTIATE_TEST_SUITE_P(Library, EveryPart,
                         ::testing::Values("washer", "pin", "box", "l_bracket", "hex_nut", "t_part",
                                           "knob", "blob", "disc"));

TEST(Parts, VolumesMatchTheirFormulas) {
    const PartLibrary lib = PartLibrary::standard();
    EXPECT_NEAR(volume(lib.at("box").mesh), 40.0 * 25 * 12, 1e-2);
    EXPECT_NEAR(volume(lib.at("l_bracket").mesh), (40.0 * 4 + 4 * 21) * 20, 1e-2);
    EXPECT_NEAR(volume(lib.at("t_part").mesh), (45.0 * 6 + 8 * 24) * 20, 1e-2);
    EXPECT_NEAR(volume(lib.at("washer").mesh), M_PI * (15 * 15 - 6.5 * 6.5) * 2.5, 0.5);
    // Hexagon area 2 sqrt(3) a^2 with apothem a = 12.
    EXPECT_NEAR(volume(lib.at("hex_nut").mesh), (2 * std::sqrt(3.0) * 144 - M_PI * 42.25) * 10, 3);
}

TEST(Parts, SymmetriesAreDeclared) {
    const PartLibrary lib = PartLibrary::standard();
    EXPECT_EQ(toString(lib.at("blob").symmetries), "none");
    EXPECT_EQ(toString(lib.at("l_bracket").symmetries), "none");
    EXPECT_EQ(toString(lib.at("hex_nut").symmetries), "c6(0,0,1) c2(1,0,0)");
    EXPECT_EQ(toString(lib.at("knob").symmetries), "cinf(0,0,1)");
    EXPECT_THROW(lib.at("nothing"), Error);
    EXPECT_GE(lib.names().size(), 8u);
}

TEST(MeshFiles, LoadsTheSickPly) {
    const std::string path =
        std::string(PICKCELL_SHARED_DATA) + "/sick_pointcloud_matching/V2D63xModel.ply";
    const Mesh mesh = loadMesh(path);
    EXPECT_EQ(mesh.vertices.size(), 77861u);
    EXPECT_EQ(mesh.triangles.size(), 154456u);
    const Eigen::Vector3f size = bounds(mesh).sizes();
    EXPECT_GT(size.maxCoeff(), 10.0f);  // a part in mm, not metres
    EXPECT_LT(size.maxCoeff(), 500.0f);
    const PartModel part = loadPart("v2d", path);
    EXPECT_LT(bounds(part.mesh).center().norm(), 1e-3f);
}

TEST(MeshFiles, StlAsciiAndBinaryGiveTheSameTriangles) {
    const std::string dir = ::testing::TempDir();
    const Mesh box = PartLibrary::standard().at("box").mesh;
    {
        std::ofstream a(dir + "/box.stl");
        a << "solid box\n";
        for (const auto& t : box.triangles) {
            a << "facet normal 0 0 0\nouter loop\n";
            for (int k = 0; k < 3; ++k) {
                const auto& v = box.vertices[t[k]];
                a << "vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
            }
            a << "endloop\nendfacet\n";
        }
        a << "endsolid box\n";
        std::ofstream b(dir + "/box_bin.stl", std::ios::binary);
        b << std::string(80, ' ');
        const uint32_t n = static_cast<uint32_t>(box.triangles.size());
        b.write(reinterpret_cast<const char*>(&n), 4);
        for (const auto& t : box.triangles) {
            const float zero[3] = {0, 0, 0};
            b.write(reinterpret_cast<const char*>(zero), 12);
            for (int k = 0; k < 3; ++k)
                b.write(reinterpret_cast<const char*>(box.vertices[t[k]].data()), 12);
            const uint16_t attr = 0;
            b.write(reinterpret_cast<const char*>(&attr), 2);
        }
    }
    const Mesh a = loadMesh(dir + "/box.stl"), b = loadMesh(dir + "/box_bin.stl");
    ASSERT_EQ(a.triangles.size(), box.triangles.size());
    ASSERT_EQ(b.triangles.size(), box.triangles.size());
    EXPECT_NEAR(volume(a), volume(box), 1e-2);
    EXPECT_NEAR(volume(b), volume(box), 1e-6);
}

TEST(MeshFiles, BadFilesThrowNamingTheFile) {
    const std::string dir = ::testing::TempDir();
    std::ofstream(dir + "/junk.stl") << "this is not a mesh";
    std::ofstream(dir + "/junk.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nend";
    std::ofstream(dir + "/mesh.obj") << "v 0 0 0";
    for (const std::string f : {"/junk.stl", "/junk.ply", "/mesh.obj", "/absent.ply"}) {
        try {
            loadMesh(dir + f);
            ADD_FAILURE() << f << " did not throw";
        } catch (const FileError& e) {
            EXPECT_NE(std::string(e.what()).find(f.substr(1)), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace pickcell::sim
