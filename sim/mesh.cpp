#include "sim/mesh.h"

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace pickcell::sim {

Eigen::AlignedBox3f bounds(const Mesh& mesh) {
    Eigen::AlignedBox3f box;
    for (const auto& v : mesh.vertices) box.extend(v);
    return box;
}

Mesh transformed(const Mesh& mesh, const Eigen::Isometry3d& T) {
    Mesh out = mesh;
    for (auto& v : out.vertices) v = (T * v.cast<double>()).cast<float>();
    return out;
}

void append(Mesh& a, const Mesh& b) {
    const int base = static_cast<int>(a.vertices.size());
    a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (const auto& t : b.triangles) a.triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

double volume(const Mesh& mesh) {
    double v = 0.0;
    for (const auto& t : mesh.triangles) {
        const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
        const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
        const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
        v += a.dot(b.cross(c));
    }
    return v / 6.0;
}

namespace {

Mesh loadPly(const std::string& path) {
    pcl::PolygonMesh poly;
    if (pcl::io::loadPLYFile(path, poly) < 0) throw FileError(path, "cannot read as PLY");
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(poly.cloud, cloud);
    Mesh mesh;
    mesh.vertices.reserve(cloud.size());
    for (const auto& p : cloud) mesh.vertices.emplace_back(p.x, p.y, p.z);
    const int n = static_cast<int>(mesh.vertices.size());
    for (const auto& polygon : poly.polygons) {
        const auto& idx = polygon.vertices;
        for (std::size_t k = 2; k < idx.size(); ++k) {
            const Eigen::Vector3i t(static_cast<int>(idx[0]), static_cast<int>(idx[k - 1]),
                                    static_cast<int>(idx[k]));
            if (t.minCoeff() < 0 || t.maxCoeff() >= n) {
                throw FileError(path, "a face refers to a vertex that does not exist");
            }
            mesh.triangles.push_back(t);
        }
    }
    return mesh;
}

// Vertices of an STL are repeated per facet; they are kept so (rendering and
// convex hulls do not need shared vertices).
Mesh loadStl(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Mesh mesh;
    // Binary STL: 80-byte header, uint32 count, 50 bytes per facet. Some binary
    // files start with "solid" too, so the size decides first.
    if (bytes.size() >= 84) {
        uint32_t count = 0;
        std::memcpy(&count, bytes.data() + 80, 4);
        if (bytes.size() == 84 + 50ull * count) {
            for (uint32_t f = 0; f < count; ++f) {
                const char* p = bytes.data() + 84 + 50ull * f + 12;  // skip the normal
                const int base = static_cast<int>(mesh.vertices.size());
                for (int k = 0; k < 3; ++k) {
                    float xyz[3];
                    std::memcpy(xyz, p + 12 * k, 12);
                    mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
                }
                mesh.triangles.emplace_back(base, base + 1, base + 2);
            }
            return mesh;
        }
    }
    std::istringstream text(bytes);
    std::string word;
    if (!(text >> word) || word != "solid") {
        throw FileError(path, "neither binary STL (size does not match the facet count) nor ascii");
    }
    std::vector<Eigen::Vector3f> corners;
    while (text >> word) {
        if (word != "vertex") continue;
        Eigen::Vector3f v;
        if (!(text >> v[0] >> v[1] >> v[2])) throw FileError(path, "malformed 'vertex' line");
        corners.push_back(v);
        if (corners.size() == 3) {
            const int base = static_cast<int>(mesh.vertices.size());
            mesh.vertices.insert(mesh.vertices.end(), corners.begin(), corners.end());
            mesh.triangles.emplace_back(base, base + 1, base + 2);
            corners.clear();
        }
    }
    return mesh;
}

}  // namespace

Mesh loadMesh(const std::string& path) {
    if (!std::filesystem::is_regular_file(path)) throw FileError(path, "no such file");
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    Mesh mesh;
    if (ext == ".ply") {
        mesh = loadPly(path);
    } else if (ext == ".stl") {
        mesh = loadStl(path);
    } else {
        throw FileError(path, "unknown mesh format '" + ext + "' (expected .ply or .stl)");
    }
    if (mesh.triangles.empty()) throw FileError(path, "holds no triangles");
    return mesh;
}

}  // namespace pickcell::sim
