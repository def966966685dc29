#include "core/recording.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/clock.h"
#include "core/error.h"
#include "core/version.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

constexpr const char* kSidecar = "recording.yaml";
constexpr const char* kRawFile = "range.png";
constexpr int kFormatVersion = 1;

// Reads key from node or throws a FileError naming the key.
template <class T>
T need(const YAML::Node& node, const char* key, const std::string& file, const std::string& where) {
    const YAML::Node v = node[key];
    if (!v) throw FileError(file, "missing key '" + where + key + "'");
    try {
        return v.as<T>();
    } catch (const YAML::Exception&) {
        throw FileError(file, "key '" + where + key + "' has a value of the wrong type");
    }
}

YAML::Node needMap(const YAML::Node& node, const char* key, const std::string& file) {
    const YAML::Node v = node[key];
    if (!v || !v.IsMap()) throw FileError(file, std::string("missing section '") + key + "'");
    return v;
}

void emitAxis(YAML::Emitter& out, const char* name, const LinearAxis& a) {
    out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "scale" << YAML::Value << a.scale;
    out << YAML::Key << "offset" << YAML::Value << a.offset;
    out << YAML::EndMap;
}

LinearAxis readAxis(const YAML::Node& s2w, const char* name, const std::string& file) {
    const YAML::Node a = needMap(s2w, name, file);
    const std::string where = std::string("sensor_to_world.") + name + ".";
    return {need<double>(a, "scale", file, where), need<double>(a, "offset", file, where)};
}

// The list section.key of n numbers, or a FileError naming it.
template <class T>
std::vector<T> readList(const YAML::Node& node, const std::string& section, const char* key, int n,
                        const std::string& file) {
    const std::string name = "'" + section + "." + key + "'";
    const YAML::Node v = node[key];
    if (!v || !v.IsSequence()) throw FileError(file, "missing list " + name);
    if (static_cast<int>(v.size()) != n) {
        throw FileError(file, "list " + name + " has " + std::to_string(v.size()) +
                                  " entries, expected " + std::to_string(n));
    }
    try {
        return v.as<std::vector<T>>();
    } catch (const YAML::Exception&) {
        throw FileError(file, "list " + name + " holds a non-number");
    }
}

bool columnTableFits(const Recording& rec) {
    const std::size_t n = rec.sensor_to_world.z_column_offset_mm.size();
    return n == 0 || n == static_cast<std::size_t>(rec.cols);
}

std::string sidecarText(const Recording& rec) {
    YAML::Emitter out;
    out.SetDoublePrecision(17);  // round-trips every double exactly
    out << YAML::Comment("pickcell recording (docs/formats.md)");
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "pickcell-recording";
    out << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
    out << YAML::Key << "pickcell_version" << YAML::Value << rec.pickcell_version;
    out << YAML::Key << "created" << YAML::Value << rec.created;

    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "vendor" << YAML::Value << rec.camera.vendor;
    out << YAML::Key << "model" << YAML::Value << rec.camera.model;
    out << YAML::Key << "serial" << YAML::Value << rec.camera.serial;
    out << YAML::Key << "firmware" << YAML::Value << rec.camera.firmware;
    out << YAML::Key << "address" << YAML::Value << rec.camera.address;
    out << YAML::EndMap;

    out << YAML::Key << "scan" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "roi_offset" << YAML::Value << rec.scan.roi_offset;
    out << YAML::Key << "profiles_per_block" << YAML::Value << rec.scan.profiles_per_block;
    out << YAML::Key << "profile_rate_hz" << YAML::Value << rec.scan.profile_rate_hz;
    out << YAML::Key << "exposure_us" << YAML::Value << rec.scan.exposure_us;
    out << YAML::Key << "y_spacing_mm" << YAML::Value << rec.scan.y_spacing_mm;
    out << YAML::Key << "trigger" << YAML::Value << rec.scan.trigger;
    out << YAML::EndMap;

    out << YAML::Key << "raw" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "file" << YAML::Value << kRawFile;
    out << YAML::Key << "rows" << YAML::Value << rec.rows;
    out << YAML::Key << "cols" << YAML::Value << rec.cols;
    out << YAML::Key << "missing_value" << YAML::Value << rec.missing_value;
    out << YAML::Key << "checksum_fnv1a64" << YAML::Value << rawChecksum(rec.raw);
    out << YAML::EndMap;

    out << YAML::Key << "sensor_to_world" << YAML::Value << YAML::BeginMap;
    emitAxis(out, "x", rec.sensor_to_world.x);
    emitAxis(out, "z", rec.sensor_to_world.z);
    if (!rec.sensor_to_world.z_column_offset_mm.empty()) {
        out << YAML::Key << "z_column_offset_mm" << YAML::Value << YAML::Flow
            << rec.sensor_to_world.z_column_offset_mm;
    }
    out << YAML::EndMap;

    std::vector<double> y, t;
    std::vector<int64_t> enc;
    for (const RowInfo& r : rec.row_info) {
        y.push_back(r.y_mm);
        t.push_back(r.timestamp_s);
        enc.push_back(r.encoder);
    }
    out << YAML::Key << "rows" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "y_mm" << YAML::Value << YAML::Flow << y;
    out << YAML::Key << "timestamp_s" << YAML::Value << YAML::Flow << t;
    out << YAML::Key << "encoder" << YAML::Value << YAML::Flow << enc;
    out << YAML::EndMap;
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

}  // namespace

std::string rawChecksum(const std::vector<uint16_t>& raw) {
    // Little-endian bytes whatever the host, so the checksum is portable.
    std::string bytes(raw.size() * 2, '\0');
    for (std::size_t i = 0; i < raw.size(); ++i) {
        bytes[2 * i] = static_cast<char>(raw[i] & 0xFF);
        bytes[2 * i + 1] = static_cast<char>(raw[i] >> 8);
    }
    return fnv1a64Hex(bytes.data(), bytes.size());
}

RangeMap toRangeMap(const Recording& rec) {
    if (!columnTableFits(rec)) {
        throw std::invalid_argument("toRangeMap: z_column_offset_mm has " +
                                    std::to_string(rec.sensor_to_world.z_column_offset_mm.size()) +
                                    " entries for " + std::to_string(rec.cols) + " columns");
    }
    RangeMap map(rec.rows, rec.cols);
    map.row_info = rec.row_info;
    const SensorToWorld& s = rec.sensor_to_world;
    map.grid.x_origin_mm = s.x.offset;
    map.grid.x_spacing_mm = s.x.scale;
    map.grid.y_origin_mm = rec.row_info.empty() ? 0.0 : rec.row_info.front().y_mm;
    map.grid.y_spacing_mm = rec.scan.y_spacing_mm;
    for (int r = 0; r < rec.rows; ++r) {
        const float y = static_cast<float>(rec.row_info[r].y_mm);
        for (int c = 0; c < rec.cols; ++c) {
            const uint16_t v = rec.raw[static_cast<std::size_t>(r) * rec.cols + c];
            if (v == rec.missing_value) continue;
            Point3f& p = map.at(r, c);
            p.x = static_cast<float>(s.x.apply(c));
            p.y = y;
            // Same operation order as mapProfiles(), so live and replayed maps agree.
            p.z = s.z_column_offset_mm.empty()
                      ? static_cast<float>(s.z.apply(v))
                      : static_cast<float>(s.z.offset + s.z.scale * v + s.z_column_offset_mm[c]);
        }
    }
    return map;
}

bool isRecording(const std::string& dir) { return fs::is_regular_file(fs::path(dir) / kSidecar); }

void saveRecording(const Recording& rec, const std::string& dir) {
    if (rec.rows <= 0 || rec.cols <= 0 ||
        rec.raw.size() != static_cast<std::size_t>(rec.rows) * rec.cols ||
        rec.row_info.size() != static_cast<std::size_t>(rec.rows) || !columnTableFits(rec)) {
        throw FileError(dir,
                        "recording to save is inconsistent (size of raw data, rows or column "
                        "table)");
    }
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw FileError(dir, "cannot create folder: " + ec.message());

    Recording copy = rec;
    if (copy.pickcell_version.empty()) copy.pickcell_version = kVersion;
    if (copy.created.empty()) copy.created = utcNowIso8601();

    // The image first, the sidecar last: a folder whose sidecar exists is complete.
    const cv::Mat raw(rec.rows, rec.cols, CV_16UC1, const_cast<uint16_t*>(rec.raw.data()));
    std::vector<uchar> png;
    if (!cv::imencode(".png", raw, png)) throw FileError(dir, "cannot encode the raw data as PNG");
    writeFileAtomically((fs::path(dir) / kRawFile).string(), std::string(png.begin(), png.end()));
    writeFileAtomically((fs::path(dir) / kSidecar).string(), sidecarText(copy));
}

Recording loadRecording(const std::string& dir) {
    const std::string sidecar = (fs::path(dir) / kSidecar).string();
    if (!fs::exists(dir)) throw FileError(dir, "no such recording");
    if (!fs::is_regular_file(sidecar)) throw FileError(sidecar, "missing: not a recording folder");
    YAML::Node root;
    try {
        root = YAML::LoadFile(sidecar);
    } catch (const YAML::Exception& e) {
        throw FileError(sidecar, std::string("not valid YAML: ") + e.what());
    }
    if (!root.IsMap() || !root["format"] ||
        root["format"].as<std::string>("") != "pickcell-recording") {
        throw FileError(sidecar,
                        "not a pickcell recording (key 'format' is not 'pickcell-recording')");
    }
    const int version = need<int>(root, "format_version", sidecar, "");
    if (version != kFormatVersion) {
        throw FileError(sidecar, "format_version " + std::to_string(version) +
                                     " is not supported (this pickcell reads version " +
                                     std::to_string(kFormatVersion) + ")");
    }
    Recording rec;
    rec.pickcell_version = need<std::string>(root, "pickcell_version", sidecar, "");
    rec.created = root["created"].as<std::string>("");

    const YAML::Node cam = needMap(root, "camera", sidecar);
    rec.camera.vendor = cam["vendor"].as<std::string>("");
    rec.camera.model = cam["model"].as<std::string>("");
    rec.camera.serial = cam["serial"].as<std::string>("");
    rec.camera.firmware = cam["firmware"].as<std::string>("");
    rec.camera.address = cam["address"].as<std::string>("");

    const YAML::Node scan = needMap(root, "scan", sidecar);
    rec.scan.roi_offset = need<int>(scan, "roi_offset", sidecar, "scan.");
    rec.scan.profiles_per_block = need<int>(scan, "profiles_per_block", sidecar, "scan.");
    rec.scan.profile_rate_hz = need<double>(scan, "profile_rate_hz", sidecar, "scan.");
    rec.scan.exposure_us = need<double>(scan, "exposure_us", sidecar, "scan.");
    rec.scan.y_spacing_mm = need<double>(scan, "y_spacing_mm", sidecar, "scan.");
    rec.scan.trigger = need<std::string>(scan, "trigger", sidecar, "scan.");

    const YAML::Node raw = needMap(root, "raw", sidecar);
    rec.rows = need<int>(raw, "rows", sidecar, "raw.");
    rec.cols = need<int>(raw, "cols", sidecar, "raw.");
    rec.missing_value = need<uint16_t>(raw, "missing_value", sidecar, "raw.");
    if (rec.rows <= 0 || rec.cols <= 0)
        throw FileError(sidecar, "raw.rows and raw.cols must be > 0");
    const std::string checksum = need<std::string>(raw, "checksum_fnv1a64", sidecar, "raw.");
    const std::string file = need<std::string>(raw, "file", sidecar, "raw.");

    const YAML::Node s2w = needMap(root, "sensor_to_world", sidecar);
    rec.sensor_to_world.x = readAxis(s2w, "x", sidecar);
    rec.sensor_to_world.z = readAxis(s2w, "z", sidecar);
    if (s2w["z_column_offset_mm"]) {
        auto& dz = rec.sensor_to_world.z_column_offset_mm;
        dz = readList<double>(s2w, "sensor_to_world", "z_column_offset_mm", rec.cols, sidecar);
        if (!std::all_of(dz.begin(), dz.end(), [](double v) { return std::isfinite(v); }))
            throw FileError(sidecar,
                            "list 'sensor_to_world.z_column_offset_mm' holds a "
                            "non-finite value");
    }

    const YAML::Node rows = needMap(root, "rows", sidecar);
    const auto y = readList<double>(rows, "rows", "y_mm", rec.rows, sidecar);
    const auto t = readList<double>(rows, "rows", "timestamp_s", rec.rows, sidecar);
    const auto enc = readList<int64_t>(rows, "rows", "encoder", rec.rows, sidecar);
    rec.row_info.resize(rec.rows);
    for (int r = 0; r < rec.rows; ++r) rec.row_info[r] = {y[r], t[r], enc[r]};

    const std::string image_path = (fs::path(dir) / file).string();
    if (!fs::is_regular_file(image_path)) throw FileError(image_path, "raw data file is missing");
    const cv::Mat img = cv::imread(image_path, cv::IMREAD_UNCHANGED);
    if (img.empty()) throw FileError(image_path, "cannot decode (corrupt or truncated PNG)");
    if (img.type() != CV_16UC1) throw FileError(image_path, "is not a 16-bit single-channel image");
    if (img.rows != rec.rows || img.cols != rec.cols) {
        throw FileError(image_path, "is " + std::to_string(img.cols) + "x" +
                                        std::to_string(img.rows) + ", sidecar says " +
                                        std::to_string(rec.cols) + "x" + std::to_string(rec.rows));
    }
    rec.raw.resize(static_cast<std::size_t>(rec.rows) * rec.cols);
    for (int r = 0; r < rec.rows; ++r) {
        const uint16_t* src = img.ptr<uint16_t>(r);
        std::copy(src, src + rec.cols, rec.raw.begin() + static_cast<std::ptrdiff_t>(r) * rec.cols);
    }
    if (rawChecksum(rec.raw) != checksum) {
        throw FileError(image_path, "checksum mismatch: the raw data is not what was recorded");
    }
    return rec;
}

}  // namespace pickcell
