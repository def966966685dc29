#include "sim/scene.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace pickcell::sim {
namespace {

constexpr const char* kFormat = "pickcell-scene";
constexpr int kFormatVersion = 1;

// An axis-aligned slab [lo, hi] in the plate frame, mapped into W.
Mesh slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Isometry3d& T) {
    Mesh m;
    for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d p((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                                (k & 4) ? hi.z() : lo.z());
        m.vertices.push_back((T * p).cast<float>());
    }
    // Corner k has bit 0 = x, bit 1 = y, bit 2 = z; faces wound outwards.
    const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces) {
        m.triangles.emplace_back(f[0], f[1], f[2]);
        m.triangles.emplace_back(f[0], f[2], f[3]);
    }
    return m;
}

void emitPose(YAML::Emitter& out, const Eigen::Isometry3d& T) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) out << T.matrix()(r, c);
    }
    out << YAML::EndSeq;
}

class Reader {
  public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    template <class T>
    T get(const YAML::Node& node, const std::string& key) const {
        const YAML::Node v = node[key];
        if (!v) throw FileError(file_, "missing key '" + key + "'");
        try {
            return v.as<T>();
        } catch (const YAML::Exception&) {
            throw FileError(file_, "key '" + key + "' has a value of the wrong type");
        }
    }

    // A rigid transform as 16 numbers, row-major; the rotation block must be
    // orthonormal to 1e-6 and the last row (0 0 0 1).
    Eigen::Isometry3d pose(const YAML::Node& node, const std::string& key) const {
        const auto v = get<std::vector<double>>(node, key);
        if (v.size() != 16) throw FileError(file_, "'" + key + "' needs 16 numbers");
        Eigen::Matrix4d M;
        for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = v[i];
        const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
        if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
            R.determinant() < 0 || (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
            throw FileError(file_, "'" + key + "' is not a rigid transform");
        }
        Eigen::Isometry3d T;
        T.matrix() = M;
        return T;
    }

    const std::string& file() const { return file_; }

  private:
    std::string file_;
};

}  // namespace

Eigen::Isometry3d platePose(const Eigen::Vector2d& center_mm, double tilt_x_rad,
                            double tilt_y_rad) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(center_mm.x(), center_mm.y(), 0.0));
    T.rotate(Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()));
    T.rotate(Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()));
    return T;
}

Mesh plateMesh(const Plate& plate) {
    const Eigen::Isometry3d& T = plate.T_world_plate;
    const double hx = plate.size_x_mm / 2, hy = plate.size_y_mm / 2;
    Mesh m = slab({-hx, -hy, -10.0}, {hx, hy, 0.0}, T);
    if (plate.bin.enabled) {
        const Bin& b = plate.bin;
        const double ix = b.inner_x_mm / 2, iy = b.inner_y_mm / 2, t = b.wall_thickness_mm;
        const double h = b.wall_height_mm;
        append(m, slab({-ix - t, -iy - t, 0}, {ix + t, -iy, h}, T));  // y- wall
        append(m, slab({-ix - t, iy, 0}, {ix + t, iy + t, h}, T));    // y+ wall
        append(m, slab({-ix - t, -iy, 0}, {-ix, iy, h}, T));          // x- wall
        append(m, slab({ix, -iy, 0}, {ix + t, iy, h}, T));            // x+ wall
    }
    return m;
}

std::string sceneToYaml(const Scene& scene) {
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << kFormat;
    out << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
    out << YAML::Key << "seed" << YAML::Value << scene.seed;
    out << YAML::Key << "plate" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "size_x_mm" << YAML::Value << scene.plate.size_x_mm;
    out << YAML::Key << "size_y_mm" << YAML::Value << scene.plate.size_y_mm;
    out << YAML::Key << "T_world_plate" << YAML::Value;
    emitPose(out, scene.plate.T_world_plate);
    const Bin& b = scene.plate.bin;
    out << YAML::Key << "bin" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "enabled" << YAML::Value << b.enabled;
    out << YAML::Key << "inner_x_mm" << YAML::Value << b.inner_x_mm;
    out << YAML::Key << "inner_y_mm" << YAML::Value << b.inner_y_mm;
    out << YAML::Key << "wall_height_mm" << YAML::Value << b.wall_height_mm;
    out << YAML::Key << "wall_thickness_mm" << YAML::Value << b.wall_thickness_mm;
    out << YAML::EndMap << YAML::EndMap;
    out << YAML::Key << "mesh_files" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, path] : scene.mesh_files)
        out << YAML::Key << name << YAML::Value << path;
    out << YAML::EndMap;
    out << YAML::Key << "parts" << YAML::Value << YAML::BeginSeq;
    for (const ScenePart& p : scene.parts) {
        out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name;
        out << YAML::Key << "T_world_part" << YAML::Value;
        emitPose(out, p.T_world_part);
        out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

void saveScene(const Scene& scene, const std::string& path) {
    writeFileAtomically(path, sceneToYaml(scene));
}

Scene loadScene(const std::string& path) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::BadFile&) {
        throw FileError(path, "cannot open");
    } catch (const YAML::Exception& e) {
        throw FileError(path, std::string("not valid YAML: ") + e.what());
    }
    const Reader r(path);
    if (!root.IsMap() || root["format"].as<std::string>("") != kFormat) {
        throw FileError(path, "not a pickcell scene (key 'format' is not 'pickcell-scene')");
    }
    if (r.get<int>(root, "format_version") != kFormatVersion) {
        throw FileError(path, "format_version is not " + std::to_string(kFormatVersion));
    }
    Scene scene;
    scene.seed = r.get<uint64_t>(root, "seed");
    const YAML::Node plate = root["plate"];
    if (!plate || !plate.IsMap()) throw FileError(path, "missing section 'plate'");
    scene.plate.size_x_mm = r.get<double>(plate, "size_x_mm");
    scene.plate.size_y_mm = r.get<double>(plate, "size_y_mm");
    scene.plate.T_world_plate = r.pose(plate, "T_world_plate");
    if (!(scene.plate.size_x_mm > 0 && scene.plate.size_y_mm > 0)) {
        throw FileError(path, "plate sizes must be > 0");
    }
    if (const YAML::Node bin = plate["bin"]) {
        Bin& b = scene.plate.bin;
        b.enabled = r.get<bool>(bin, "enabled");
        b.inner_x_mm = r.get<double>(bin, "inner_x_mm");
        b.inner_y_mm = r.get<double>(bin, "inner_y_mm");
        b.wall_height_mm = r.get<double>(bin, "wall_height_mm");
        b.wall_thickness_mm = r.get<double>(bin, "wall_thickness_mm");
    }
    if (const YAML::Node files = root["mesh_files"]) {
        if (!files.IsMap()) throw FileError(path, "'mesh_files' must map part names to paths");
        for (const auto& kv : files) {
            scene.mesh_files[kv.first.as<std::string>()] = kv.second.as<std::string>();
        }
    }
    const YAML::Node parts = root["parts"];
    if (!parts || !parts.IsSequence()) throw FileError(path, "missing list 'parts'");
    for (std::size_t i = 0; i < parts.size(); ++i) {
        if (!parts[i].IsMap())
            throw FileError(path, "parts[" + std::to_string(i) + "] is not a map");
        ScenePart p;
        p.name = r.get<std::string>(parts[i], "name");
        p.T_world_part = r.pose(parts[i], "T_world_part");
        scene.parts.push_back(p);
    }
    return scene;
}

}  // namespace pickcell::sim
