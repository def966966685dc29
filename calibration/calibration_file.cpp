#include "calibration/calibration_file.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>

#include "calibration/yaml_file.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace pickcell {
namespace {

constexpr const char* kFormat = "pickcell-calibration-1";
constexpr double kDeg = M_PI / 180.0;

const std::set<std::string> kProvenanceKeys = {"created", "source", "pickcell_version",
                                               "rms_mm",  "max_mm", "samples"};

// Reads one section, naming "section.key" in every error. Keys outside
// `known` are refused first, so a misspelt key is named as such rather than
// as the correct one missing.
class SectionReader {
  public:
    SectionReader(const YAML::Node& node, std::string name, std::string path,
                  std::set<std::string> known)
        : node_(node), name_(std::move(name)), path_(std::move(path)), known_(std::move(known)) {
        if (!node_.IsMap()) fail(name_, "must be a mapping");
        known_.insert(kProvenanceKeys.begin(), kProvenanceKeys.end());
        for (const auto& kv : node_) {
            const std::string key = kv.first.as<std::string>();
            if (!known_.count(key)) {
                std::string list;
                for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
                fail(name_ + "." + key, "is an unknown key (known: " + list + ")");
            }
        }
    }

    double number(const char* key, double min, double max) {
        const YAML::Node n = need(key);
        const double v = n.IsScalar() ? n.as<double>(std::nan("")) : std::nan("");
        if (!(v >= min && v <= max)) {
            std::ostringstream s;
            s << "= '" << YAML::Dump(n) << "' must be a number in [" << min << ", " << max << "]";
            fail(full(key), s.str());
        }
        return v;
    }
    std::string text(const char* key) {
        const YAML::Node n = need(key);
        if (!n.IsScalar()) fail(full(key), "must be text");
        return n.as<std::string>();
    }
    std::vector<double> list(const char* key, double min, double max, std::size_t length = 0) {
        const YAML::Node n = need(key);
        if (!n.IsSequence()) fail(full(key), "must be a list of numbers");
        if (length && n.size() != length)
            fail(full(key),
                 "needs " + std::to_string(length) + " numbers, has " + std::to_string(n.size()));
        std::vector<double> v;
        for (std::size_t i = 0; i < n.size(); ++i) {
            const double x = n[i].IsScalar() ? n[i].as<double>(std::nan("")) : std::nan("");
            if (!(x >= min && x <= max)) {
                std::ostringstream s;
                s << "[" << i << "] = '" << YAML::Dump(n[i]) << "' must be a number in [" << min
                  << ", " << max << "]";
                fail(full(key), s.str());
            }
            v.push_back(x);
        }
        return v;
    }
    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw FileError(path_, "calibration: '" + key + "' " + what);
    }

  private:
    std::string full(const char* key) const { return name_ + "." + key; }
    YAML::Node need(const char* key) {
        const YAML::Node n = node_[key];
        if (!n) fail(full(key), "is missing");
        return n;
    }

    YAML::Node node_;
    std::string name_, path_;
    std::set<std::string> known_;
};

Provenance readProvenance(SectionReader& r) {
    Provenance p;
    p.created = r.text("created");
    p.source = r.text("source");
    p.pickcell_version = r.text("pickcell_version");
    p.rms_mm = r.number("rms_mm", 0.0, 1e3);
    p.max_mm = r.number("max_mm", 0.0, 1e3);
    p.samples = static_cast<int>(r.number("samples", 0.0, 1e9));
    return p;
}

void writeProvenance(std::ostream& s, const Provenance& p) {
    s << "  created: \"" << p.created << "\"\n"
      << "  source: \"" << p.source << "\"\n"
      << "  pickcell_version: \"" << p.pickcell_version << "\"\n"
      << "  rms_mm: " << p.rms_mm << "\n"
      << "  max_mm: " << p.max_mm << "\n"
      << "  samples: " << p.samples << "\n";
}

void writeList(std::ostream& s, const char* key, const std::vector<double>& v) {
    s << "  " << key << ": [";
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
    s << "]\n";
}

}  // namespace

bool isRigid(const Eigen::Matrix4d& T, std::string* error) {
    std::string e;
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    if (!T.allFinite())
        e = "has a value that is not finite";
    else if (!T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9))
        e = "last row must be 0 0 0 1";
    else if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6))
        e = "rotation part is not orthonormal";
    else if (R.determinant() < 0.0)
        e = "rotation part is a reflection (determinant -1)";
    if (error) *error = e;
    return e.empty();
}

std::string CalibrationFile::summary(const std::string& path) const {
    std::ostringstream s;
    s << path << ":";
    if (sensor) {
        s << " sensor " << sensor->provenance.created << " (rms " << sensor->provenance.rms_mm
          << " mm)";
    } else {
        s << " sensor nominal (Scan3d)";
    }
    if (robot) {
        s << ", robot " << robot->provenance.created << " (" << robot->provenance.samples
          << " pairs, rms " << robot->provenance.rms_mm << " mm)";
    } else {
        s << ", T_robot_world identity (robot not calibrated)";
    }
    return s.str();
}

void saveCalibrationFile(const CalibrationFile& file, const std::string& path) {
    std::ostringstream s;
    s << std::setprecision(17);
    s << "# pickcell calibration (docs/formats.md): sensor correction from a step gauge,\n"
      << "# z_cal = range_scale z + range_offset_mm + tan(tilt_x) x + tan(tilt_y) y + k[col],\n"
      << "# and T_robot_world (world -> robot base, row-major 4x4, mm).\n"
      << "format: " << kFormat << "\n";
    if (file.sensor) {
        const SensorCalibration& c = file.sensor->calibration;
        s << "sensor:\n"
          << "  range_scale: " << c.range_scale << "\n"
          << "  range_offset_mm: " << c.range_offset_mm << "\n"
          << "  tilt_x_deg: " << c.tilt_x_rad / kDeg << "\n"
          << "  tilt_y_deg: " << c.tilt_y_rad / kDeg << "\n";
        writeList(s, "column_correction_mm", c.column_correction_mm);
        s << "  gauge: \"" << file.sensor->gauge << "\"\n";
        writeProvenance(s, file.sensor->provenance);
    }
    if (file.robot) {
        std::vector<double> m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m.push_back(file.robot->T_robot_world.matrix()(r, c));
        s << "robot:\n";
        writeList(s, "T_robot_world", m);
        writeList(s, "residuals_mm", file.robot->residuals_mm);
        writeProvenance(s, file.robot->provenance);
    }
    writeFileAtomically(path, s.str());
}

CalibrationFile loadCalibrationFile(const std::string& path) {
    const YAML::Node root = loadYamlMapping(path, "calibration file");
    for (const auto& kv : root) {
        const std::string key = kv.first.as<std::string>();
        if (key != "format" && key != "sensor" && key != "robot")
            throw FileError(path, "calibration: '" + key +
                                      "' is an unknown key (known: format, robot, sensor)");
    }
    if (!root["format"] || root["format"].as<std::string>("") != kFormat)
        throw FileError(path, std::string("calibration: 'format' must be ") + kFormat);
    CalibrationFile file;
    if (root["sensor"]) {
        SectionReader r(root["sensor"], "sensor", path,
                        {"range_scale", "range_offset_mm", "tilt_x_deg", "tilt_y_deg",
                         "column_correction_mm", "gauge"});
        SensorCalibrationRecord rec;
        SensorCalibration& c = rec.calibration;
        c.range_scale = r.number("range_scale", 0.5, 2.0);
        c.range_offset_mm = r.number("range_offset_mm", -1e4, 1e4);
        c.tilt_x_rad = r.number("tilt_x_deg", -10.0, 10.0) * kDeg;
        c.tilt_y_rad = r.number("tilt_y_deg", -10.0, 10.0) * kDeg;
        c.column_correction_mm = r.list("column_correction_mm", -10.0, 10.0);
        rec.gauge = r.text("gauge");
        rec.provenance = readProvenance(r);
        file.sensor = rec;
    }
    if (root["robot"]) {
        SectionReader r(root["robot"], "robot", path, {"T_robot_world", "residuals_mm"});
        RobotCalibrationRecord rec;
        const std::vector<double> m = r.list("T_robot_world", -1e6, 1e6, 16);
        Eigen::Matrix4d T;
        for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = m[static_cast<std::size_t>(i)];
        std::string why;
        if (!isRigid(T, &why)) r.fail("robot.T_robot_world", why);
        rec.T_robot_world.matrix() = T;
        rec.residuals_mm = r.list("residuals_mm", 0.0, 1e3);
        rec.provenance = readProvenance(r);
        file.robot = rec;
    }
    return file;
}

CalibrationFile loadOrEmptyCalibrationFile(const std::string& path) {
    if (!std::filesystem::exists(path)) return {};
    return loadCalibrationFile(path);
}

}  // namespace pickcell
