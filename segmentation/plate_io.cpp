// The plate model file: a few numbers, written by `pickcell calibrate plate`.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "segmentation/plate.h"

namespace pickcell {
namespace {

double number(const YAML::Node& root, const char* key, const std::string& path) {
    const YAML::Node node = root[key];
    if (!node) throw FileError(path, std::string("plate model: missing key '") + key + "'");
    try {
        const double v = node.as<double>();
        if (!std::isfinite(v)) throw YAML::Exception(YAML::Mark(), "not finite");
        return v;
    } catch (const YAML::Exception&) {
        throw FileError(path, std::string("plate model: '") + key + "' is not a finite number");
    }
}

}  // namespace

void savePlateModel(const PlateModel& model, const std::string& path) {
    std::ostringstream s;
    s << std::setprecision(17);
    s << "# pickcell plate model (segmentation/plate.h): plate cells have height <= margin,\n"
      << "# height = normal . p - offset_mm (plane) or z - z_max_mm (zmax), in mm.\n"
      << "format: pickcell-plate-1\n"
      << "method: " << model.method << "\n"
      << "z_max_mm: " << model.z_max_mm << "\n"
      << "normal: [" << model.normal[0] << ", " << model.normal[1] << ", " << model.normal[2]
      << "]\n"
      << "offset_mm: " << model.offset_mm << "\n"
      << "rms_mm: " << model.rms_mm << "\n"
      << "inliers: " << model.inliers << "\n"
      << "valid_cells: " << model.valid_cells << "\n";
    writeFileAtomically(path, s.str());
}

PlateModel loadPlateModel(const std::string& path) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::BadFile&) {
        throw FileError(path, "cannot open plate model");
    } catch (const YAML::Exception& e) {
        throw FileError(path, std::string("plate model is not valid YAML: ") + e.what());
    }
    if (!root.IsMap()) throw FileError(path, "plate model: expected a YAML mapping");
    if (!root["format"] || root["format"].as<std::string>("") != "pickcell-plate-1") {
        throw FileError(path, "plate model: 'format' must be pickcell-plate-1");
    }
    PlateModel m;
    m.method = root["method"] ? root["method"].as<std::string>("") : "";
    if (m.method != "plane" && m.method != "zmax") {
        throw FileError(path, "plate model: 'method' must be plane or zmax");
    }
    m.z_max_mm = number(root, "z_max_mm", path);
    m.offset_mm = number(root, "offset_mm", path);
    m.rms_mm = number(root, "rms_mm", path);
    m.inliers = static_cast<int>(number(root, "inliers", path));
    m.valid_cells = static_cast<int>(number(root, "valid_cells", path));
    const YAML::Node n = root["normal"];
    if (!n || !n.IsSequence() || n.size() != 3) {
        throw FileError(path, "plate model: 'normal' must be a list of 3 numbers");
    }
    double len2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        m.normal[k] = n[k].as<double>(std::nan(""));
        len2 += m.normal[k] * m.normal[k];
    }
    // A normal that is not unit or points down would silently misclassify every cell.
    if (!(std::abs(len2 - 1.0) < 1e-6) || !(m.normal[2] > 0.0)) {
        throw FileError(path, "plate model: 'normal' must be a unit vector with positive z");
    }
    return m;
}

}  // namespace pickcell
