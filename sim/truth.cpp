#include "sim/truth.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace pickcell::sim {
namespace {

constexpr const char* kTruthFile = "truth.yaml";
constexpr const char* kLabelFile = "labels.png";
constexpr int kLabelBias = 3;  // stored value = label + 3 >= 0

void emitInts(YAML::Emitter& out, const std::vector<int>& v) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int x : v) out << x;
    out << YAML::EndSeq;
}

template <class T>
T need(const YAML::Node& n, const char* key, const std::string& file) {
    const YAML::Node v = n[key];
    if (!v) throw FileError(file, std::string("missing key '") + key + "'");
    try {
        return v.as<T>();
    } catch (const YAML::Exception&) {
        throw FileError(file, std::string("key '") + key + "' has a value of the wrong type");
    }
}

}  // namespace

void saveTruth(const GroundTruth& truth, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw FileError(dir, "cannot create folder: " + ec.message());
    cv::Mat img(truth.rows, truth.cols, CV_16UC1);
    for (int r = 0; r < truth.rows; ++r) {
        for (int c = 0; c < truth.cols; ++c) {
            img.at<uint16_t>(r, c) = static_cast<uint16_t>(truth.label(r, c) + kLabelBias);
        }
    }
    std::vector<uchar> png;
    if (!cv::imencode(".png", img, png)) throw FileError(dir, "cannot encode the label map");
    writeFileAtomically((fs::path(dir) / kLabelFile).string(), std::string(png.begin(), png.end()));

    YAML::Emitter out;
    out.SetDoublePrecision(17);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "pickcell-truth";
    out << YAML::Key << "format_version" << YAML::Value << 1;
    out << YAML::Key << "seed" << YAML::Value << truth.seed;
    out << YAML::Key << "y_origin_offset_mm" << YAML::Value << truth.y_origin_offset_mm;
    out << YAML::Key << "labels" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "file" << YAML::Value << kLabelFile;
    out << YAML::Key << "rows" << YAML::Value << truth.rows;
    out << YAML::Key << "cols" << YAML::Value << truth.cols;
    out << YAML::Key << "encoding" << YAML::Value
        << "value = label + 3; label: part id >= 0, -1 plate/bin, -2 missing, -3 outlier";
    out << YAML::EndMap;
    out << YAML::Key << "parts" << YAML::Value << YAML::BeginSeq;
    for (const PartTruth& p : truth.parts) {
        out << YAML::BeginMap;
        out << YAML::Key << "id" << YAML::Value << p.id;
        out << YAML::Key << "name" << YAML::Value << p.name;
        out << YAML::Key << "T_world_part" << YAML::Value << YAML::Flow << YAML::BeginSeq;
        for (int i = 0; i < 16; ++i) out << p.T_world_part.matrix()(i / 4, i % 4);
        out << YAML::EndSeq;
        out << YAML::Key << "symmetry" << YAML::Value << toString(p.symmetries);
        out << YAML::Key << "visible_cells" << YAML::Value << p.visible_cells;
        out << YAML::Key << "alone_cells" << YAML::Value << p.alone_cells;
        out << YAML::Key << "visible_fraction" << YAML::Value << p.visible_fraction;
        out << YAML::Key << "occludes" << YAML::Value;
        emitInts(out, p.occludes);
        out << YAML::Key << "occluded_by" << YAML::Value;
        emitInts(out, p.occluded_by);
        out << YAML::Key << "occluded_by_cells" << YAML::Value;
        emitInts(out, p.occluded_by_cells);
        out << YAML::Key << "pickable" << YAML::Value << p.pickable;
        out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
    writeFileAtomically((fs::path(dir) / kTruthFile).string(), std::string(out.c_str()) + "\n");
}

GroundTruth loadTruth(const std::string& dir) {
    const std::string file = (fs::path(dir) / kTruthFile).string();
    YAML::Node root;
    try {
        root = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
        throw FileError(file, "cannot open");
    } catch (const YAML::Exception& e) {
        throw FileError(file, std::string("not valid YAML: ") + e.what());
    }
    if (!root.IsMap() || root["format"].as<std::string>("") != "pickcell-truth") {
        throw FileError(file, "not a pickcell ground truth (key 'format' is not 'pickcell-truth')");
    }
    GroundTruth t;
    t.seed = need<uint64_t>(root, "seed", file);
    t.y_origin_offset_mm = need<double>(root, "y_origin_offset_mm", file);
    const YAML::Node labels = root["labels"];
    if (!labels) throw FileError(file, "missing section 'labels'");
    t.rows = need<int>(labels, "rows", file);
    t.cols = need<int>(labels, "cols", file);
    const std::string image = (fs::path(dir) / need<std::string>(labels, "file", file)).string();
    const cv::Mat img = cv::imread(image, cv::IMREAD_UNCHANGED);
    if (img.empty() || img.type() != CV_16UC1 || img.rows != t.rows || img.cols != t.cols) {
        throw FileError(image, "missing, corrupt or not a " + std::to_string(t.rows) + " x " +
                                   std::to_string(t.cols) + " 16-bit label map");
    }
    t.labels.resize(static_cast<std::size_t>(t.rows) * t.cols);
    for (int r = 0; r < t.rows; ++r) {
        for (int c = 0; c < t.cols; ++c) {
            t.labels[static_cast<std::size_t>(r) * t.cols + c] =
                static_cast<int16_t>(img.at<uint16_t>(r, c) - kLabelBias);
        }
    }
    const YAML::Node parts = root["parts"];
    if (!parts || !parts.IsSequence()) throw FileError(file, "missing list 'parts'");
    for (const YAML::Node& n : parts) {
        PartTruth p;
        p.id = need<int>(n, "id", file);
        p.name = need<std::string>(n, "name", file);
        const auto m = need<std::vector<double>>(n, "T_world_part", file);
        if (m.size() != 16) throw FileError(file, "'T_world_part' needs 16 numbers");
        for (int i = 0; i < 16; ++i) p.T_world_part.matrix()(i / 4, i % 4) = m[i];
        p.visible_cells = need<int>(n, "visible_cells", file);
        p.alone_cells = need<int>(n, "alone_cells", file);
        p.visible_fraction = need<double>(n, "visible_fraction", file);
        p.occludes = need<std::vector<int>>(n, "occludes", file);
        p.occluded_by = need<std::vector<int>>(n, "occluded_by", file);
        p.occluded_by_cells = need<std::vector<int>>(n, "occluded_by_cells", file);
        if (p.occluded_by_cells.size() != p.occluded_by.size()) {
            throw FileError(file, "part " + std::to_string(p.id) +
                                      ": 'occluded_by_cells' needs one count per 'occluded_by'");
        }
        p.pickable = need<bool>(n, "pickable", file);
        t.parts.push_back(p);
    }
    return t;
}

}  // namespace pickcell::sim
