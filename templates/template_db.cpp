#include "templates/template_db.h"

#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/clock.h"
#include "core/cloud_io.h"
#include "core/error.h"
#include "core/version.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

// The unorganised point sets a model gives a template, each in a file of
// its own: key in the index, file member, points member.
struct PointFile {
    const char* key;
    std::string TemplateEntry::*file;
    std::vector<Eigen::Vector3f> Template::*points;
};
const PointFile kPointFiles[] = {
    {"silhouette", &TemplateEntry::silhouette_file, &Template::silhouette},
    {"body", &TemplateEntry::body_file, &Template::body},
};

constexpr const char* kIndex = "templates.yaml";
constexpr int kFormatVersion = 1;
constexpr double kDegToRad = M_PI / 180.0;

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open");
    return std::string(std::istreambuf_iterator<char>(in), {});
}

pcl::PointCloud<pcl::PointXYZ> unorganised(const std::vector<Eigen::Vector3f>& points) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (const Eigen::Vector3f& p : points) cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    return cloud;
}

std::vector<Eigen::Vector3f> finitePoints(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    std::vector<Eigen::Vector3f> points;
    for (const pcl::PointXYZ& p : cloud) {
        if (std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
    }
    return points;
}

std::string pcdBytes(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::string& tmp_path);

// The template's points as a PCD: organised (its map) or, for a points-only
// template, unorganised.
std::string pcdBytes(const Template& t, const std::string& tmp_path) {
    const pcl::PointCloud<pcl::PointXYZ> cloud =
        t.map.empty() ? unorganised(t.points) : toPcl(t.map);
    if (cloud.empty()) throw Error("template of part '" + t.part + "' has no points");
    return pcdBytes(cloud, tmp_path);
}

std::string pcdBytes(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::string& tmp_path) {
    const pcl::console::VERBOSITY_LEVEL old = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    int rc = -1;
    try {
        rc = pcl::io::savePCDFileBinary(tmp_path, cloud);
    } catch (const pcl::PCLException&) {
    }
    pcl::console::setVerbosityLevel(old);
    if (rc != 0) throw FileError(tmp_path, "cannot write the template file");
    std::string bytes = readFile(tmp_path);
    fs::remove(tmp_path);
    return bytes;
}

void loadTemplateFile(TemplateEntry& e, const std::string& path, const YAML::Node& node) {
    const pcl::PointCloud<pcl::PointXYZ> cloud = loadPcdCloud(path);
    if (cloud.height > 1) {
        e.tmpl.map = fromPcl(cloud);
        // The nominal grid is the taught one, not an estimate.
        const YAML::Node g = node["grid"];
        if (g) {
            e.tmpl.map.grid = {g["x_origin_mm"].as<double>(), g["x_spacing_mm"].as<double>(),
                               g["y_origin_mm"].as<double>(), g["y_spacing_mm"].as<double>()};
        }
    } else {
        e.tmpl.points = finitePoints(cloud);
    }
}

// A file named by the index, inside the database, matching its checksum.
std::string checkedFile(const std::string& dir, const std::string& file,
                        const std::string& checksum, const std::string& index, std::size_t k,
                        const YAML::Node& n);

// Throws FileError "index: template N (part P): what".
[[noreturn]] void badEntry(const std::string& index, std::size_t k, const YAML::Node& node,
                           const std::string& what) {
    std::string who = "entry " + std::to_string(k + 1);
    if (node.IsMap() && node["id"]) who += " (id " + node["id"].as<std::string>("?") + ")";
    throw FileError(index, who + ": " + what);
}

TemplateEntry parseEntry(const YAML::Node& n, std::size_t k, const std::string& dir,
                         const std::string& index) {
    if (!n.IsMap()) badEntry(index, k, n, "is not a map");
    TemplateEntry e;
    try {
        e.tmpl.id = n["id"].as<int>();
        e.tmpl.part = n["part"].as<std::string>();
        e.file = n["file"].as<std::string>();
    } catch (const YAML::Exception&) {
        badEntry(index, k, n, "needs 'id' (integer), 'part' and 'file'");
    }
    if (e.tmpl.part.empty()) badEntry(index, k, n, "'part' is empty");
    if (e.file.find('/') != std::string::npos || e.file.find("..") != std::string::npos) {
        badEntry(index, k, n, "'file' must be a plain file name inside the database");
    }
    e.face = n["face"].as<std::string>("");
    e.source = n["source"].as<std::string>("");
    e.created = n["created"].as<std::string>("");
    e.pickcell_version = n["pickcell_version"].as<std::string>("");
    Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();
    if (n["symmetry_point"]) {
        try {
            const auto v = n["symmetry_point"].as<std::vector<double>>();
            if (v.size() != 3) throw YAML::Exception(YAML::Mark::null_mark(), "size");
            axis_point = Eigen::Vector3d(v[0], v[1], v[2]);
        } catch (const YAML::Exception&) {
            badEntry(index, k, n, "'symmetry_point' must be 3 numbers (mm)");
        }
    }
    const auto symmetry = parseSymmetry(n["symmetry"].as<std::string>("none"), axis_point);
    if (!symmetry) badEntry(index, k, n, "'symmetry' must be none, cN:axis or continuous:axis");
    e.tmpl.symmetry = *symmetry;
    if (n["grasps"]) {
        if (!n["grasps"].IsSequence()) badEntry(index, k, n, "'grasps' must be a list");
        for (const YAML::Node& g : n["grasps"]) {
            const auto pose = parseGrasp(g.as<std::string>(""));
            if (!pose)
                badEntry(index, k, n,
                         "grasp '" + g.as<std::string>("") + "' is not x,y,z,roll,pitch,yaw");
            e.tmpl.grasps.push_back(*pose);
        }
    }
    if (n["model_pose"]) {
        const auto pose = parseGrasp(n["model_pose"].as<std::string>(""));
        if (!pose) badEntry(index, k, n, "'model_pose' is not x,y,z,roll,pitch,yaw");
        e.tmpl.T_template_model = *pose;
    }
    try {
        if (n["min_overlap_percent"])
            e.tmpl.min_overlap_percent = n["min_overlap_percent"].as<double>();
        if (n["max_error_mm"]) e.tmpl.max_error_mm = n["max_error_mm"].as<double>();
    } catch (const YAML::Exception&) {
        badEntry(index, k, n, "thresholds must be numbers");
    }
    if (e.tmpl.min_overlap_percent &&
        (*e.tmpl.min_overlap_percent < 0 || *e.tmpl.min_overlap_percent > 100)) {
        badEntry(index, k, n, "'min_overlap_percent' must lie in [0, 100]");
    }
    const std::string path =
        checkedFile(dir, e.file, n["checksum_fnv1a64"].as<std::string>(""), index, k, n);
    try {
        loadTemplateFile(e, path, n);
    } catch (const YAML::Exception&) {
        badEntry(index, k, n, "'grid' must hold x/y origin and spacing in mm");
    }
    if (templatePoints(e.tmpl).empty()) badEntry(index, k, n, "template has no points");
    for (const PointFile& f : kPointFiles) {
        if (!n[f.key]) continue;
        std::string& file = e.*f.file;
        file = n[f.key].as<std::string>("");
        const std::string f_path =
            checkedFile(dir, file, n[std::string(f.key) + "_checksum_fnv1a64"].as<std::string>(""),
                        index, k, n);
        (e.tmpl.*f.points) = finitePoints(loadPcdCloud(f_path));
        if ((e.tmpl.*f.points).empty())
            badEntry(index, k, n, std::string(f.key) + " has no points");
    }
    return e;
}

std::string checkedFile(const std::string& dir, const std::string& file,
                        const std::string& checksum, const std::string& index, std::size_t k,
                        const YAML::Node& n) {
    if (file.empty() || file.find('/') != std::string::npos ||
        file.find("..") != std::string::npos) {
        badEntry(index, k, n, "'" + file + "' must be a plain file name inside the database");
    }
    const std::string path = (fs::path(dir) / file).string();
    if (!fs::is_regular_file(path)) badEntry(index, k, n, "file '" + file + "' is missing");
    const std::string bytes = readFile(path);
    if (checksum != fnv1a64Hex(bytes.data(), bytes.size())) {
        badEntry(index, k, n, "file '" + file + "' does not match its checksum (corrupt)");
    }
    return path;
}

}  // namespace

std::optional<Eigen::Isometry3d> parseGrasp(const std::string& text) {
    std::vector<double> v;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        try {
            std::size_t used = 0;
            v.push_back(std::stod(item, &used));
            if (item.find_first_not_of(" \t", used) != std::string::npos) return std::nullopt;
        } catch (const std::exception&) {
            return std::nullopt;
        }
    }
    if (v.size() != 6) return std::nullopt;
    for (double x : v) {
        if (!std::isfinite(x)) return std::nullopt;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(v[5] * kDegToRad, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(v[4] * kDegToRad, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(v[3] * kDegToRad, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return T;
}

std::string formatGrasp(const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.rotation();
    // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(1,0)/R(0,0) = tan y, R(2,1)/R(2,2) = tan r.
    const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const double roll = std::atan2(R(2, 1), R(2, 2));
    const double v[6] = {T.translation().x(), T.translation().y(), T.translation().z(),
                         roll / kDegToRad,    pitch / kDegToRad,   yaw / kDegToRad};
    std::ostringstream s;
    s.precision(17);
    for (int k = 0; k < 6; ++k) s << (k ? "," : "") << v[k] + 0.0;  // + 0.0: no "-0"
    return s.str();
}

TemplateDatabase TemplateDatabase::open(const std::string& dir) {
    const std::string index = (fs::path(dir) / kIndex).string();
    if (!fs::is_regular_file(index))
        throw FileError(dir, "not a template database (no templates.yaml)");
    YAML::Node root;
    try {
        root = YAML::LoadFile(index);
    } catch (const YAML::Exception& e) {
        throw FileError(index, std::string("not valid YAML: ") + e.what());
    }
    if (!root.IsMap() || root["format"].as<std::string>("") != "pickcell-templates") {
        throw FileError(index,
                        "not a pickcell template index (format is not 'pickcell-templates')");
    }
    if (root["format_version"].as<int>(-1) != kFormatVersion) {
        throw FileError(index, "format_version is not " + std::to_string(kFormatVersion));
    }
    TemplateDatabase db;
    db.dir_ = dir;
    const YAML::Node list = root["templates"];
    if (list && !list.IsSequence()) throw FileError(index, "'templates' must be a list");
    std::set<int> ids;
    for (std::size_t k = 0; list && k < list.size(); ++k) {
        TemplateEntry e = parseEntry(list[k], k, dir, index);
        if (!ids.insert(e.tmpl.id).second) badEntry(index, k, list[k], "duplicate id");
        db.entries_.push_back(std::move(e));
    }
    return db;
}

TemplateDatabase TemplateDatabase::openOrCreate(const std::string& dir) {
    if (fs::is_regular_file(fs::path(dir) / kIndex)) return open(dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw FileError(dir, "cannot create the database folder: " + ec.message());
    TemplateDatabase db;
    db.dir_ = dir;
    db.writeIndex();
    return db;
}

std::vector<Template> TemplateDatabase::templates() const {
    std::vector<Template> out;
    for (const TemplateEntry& e : entries_) out.push_back(e.tmpl);
    return out;
}

int TemplateDatabase::add(TemplateEntry e) {
    int id = 1;
    for (const TemplateEntry& x : entries_) id = std::max(id, x.tmpl.id + 1);
    e.tmpl.id = id;
    std::string safe = e.tmpl.part;
    for (char& ch : safe) {
        if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
    }
    e.file = safe + "-" + std::to_string(id) + ".pcd";
    if (e.created.empty()) e.created = utcNowIso8601();
    if (e.pickcell_version.empty()) e.pickcell_version = kVersion;
    const std::string path = (fs::path(dir_) / e.file).string();
    writeFileAtomically(path, pcdBytes(e.tmpl, path + ".pcl-tmp"));
    for (const PointFile& f : kPointFiles) {
        std::string& file = e.*f.file;
        file.clear();
        if ((e.tmpl.*f.points).empty()) continue;
        file = safe + "-" + std::to_string(id) + "-" + f.key + ".pcd";
        const std::string f_path = (fs::path(dir_) / file).string();
        writeFileAtomically(f_path, pcdBytes(unorganised(e.tmpl.*f.points), f_path + ".pcl-tmp"));
    }
    entries_.push_back(std::move(e));
    writeIndex();
    return id;
}

void TemplateDatabase::remove(int id) {
    const auto it = std::find_if(entries_.begin(), entries_.end(),
                                 [id](const TemplateEntry& e) { return e.tmpl.id == id; });
    if (it == entries_.end())
        throw Error("template database " + dir_ + " has no template " + std::to_string(id));
    const std::string file = (fs::path(dir_) / it->file).string();
    std::vector<std::string> point_files;
    for (const PointFile& f : kPointFiles)
        if (!((*it).*f.file).empty())
            point_files.push_back((fs::path(dir_) / (*it).*f.file).string());
    entries_.erase(it);
    writeIndex();  // the index forgets it first; an orphan file is harmless
    fs::remove(file);
    for (const std::string& f : point_files) fs::remove(f);
}

void TemplateDatabase::writeIndex() const {
    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << YAML::Comment("pickcell template database (docs/formats.md)");
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "pickcell-templates";
    out << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
    out << YAML::Key << "templates" << YAML::Value << YAML::BeginSeq;
    for (const TemplateEntry& e : entries_) {
        const Template& t = e.tmpl;
        const std::string bytes = readFile((fs::path(dir_) / e.file).string());
        out << YAML::BeginMap;
        out << YAML::Key << "id" << YAML::Value << t.id;
        out << YAML::Key << "part" << YAML::Value << t.part;
        out << YAML::Key << "file" << YAML::Value << e.file;
        out << YAML::Key << "checksum_fnv1a64" << YAML::Value
            << fnv1a64Hex(bytes.data(), bytes.size());
        out << YAML::Key << "face" << YAML::Value << e.face;
        out << YAML::Key << "symmetry" << YAML::Value << toString(t.symmetry);
        out << YAML::Key << "symmetry_point" << YAML::Value << YAML::Flow
            << std::vector<double>{t.symmetry.point.x(), t.symmetry.point.y(),
                                   t.symmetry.point.z()};
        out << YAML::Key << "grasps" << YAML::Value << YAML::BeginSeq;
        for (const Eigen::Isometry3d& g : t.grasps) out << formatGrasp(g);
        out << YAML::EndSeq;
        if (t.min_overlap_percent)
            out << YAML::Key << "min_overlap_percent" << YAML::Value << *t.min_overlap_percent;
        if (t.max_error_mm) out << YAML::Key << "max_error_mm" << YAML::Value << *t.max_error_mm;
        if (!t.map.empty()) {
            const GridSpec& g = t.map.grid;
            out << YAML::Key << "grid" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
                << "x_origin_mm" << YAML::Value << g.x_origin_mm << YAML::Key << "x_spacing_mm"
                << YAML::Value << g.x_spacing_mm << YAML::Key << "y_origin_mm" << YAML::Value
                << g.y_origin_mm << YAML::Key << "y_spacing_mm" << YAML::Value << g.y_spacing_mm
                << YAML::EndMap;
        }
        for (const PointFile& f : kPointFiles) {
            const std::string& file = e.*f.file;
            if (file.empty()) continue;
            const std::string f_bytes = readFile((fs::path(dir_) / file).string());
            out << YAML::Key << f.key << YAML::Value << file;
            out << YAML::Key << std::string(f.key) + "_checksum_fnv1a64" << YAML::Value
                << fnv1a64Hex(f_bytes.data(), f_bytes.size());
        }
        if (!e.tmpl.T_template_model.isApprox(Eigen::Isometry3d::Identity())) {
            out << YAML::Key << "model_pose" << YAML::Value << formatGrasp(e.tmpl.T_template_model);
        }
        out << YAML::Key << "source" << YAML::Value << e.source;
        out << YAML::Key << "created" << YAML::Value << e.created;
        out << YAML::Key << "pickcell_version" << YAML::Value << e.pickcell_version;
        out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
    writeFileAtomically((fs::path(dir_) / kIndex).string(), std::string(out.c_str()) + "\n");
}

}  // namespace pickcell
