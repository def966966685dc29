// Height-map side of core/cloud_io.h: 16-bit PNG/PGM and SICK AppEngine JSON.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/base64.h"
#include "core/cloud_io.h"
#include "core/error.h"
#include "core/version.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

// The recording a height map stands for: x and z linear in column and value,
// y linear in row (no stage metadata in a plain image).
Recording heightMapAsRecording(int rows, int cols, std::vector<uint16_t> raw,
                               const HeightMapScale& s) {
    Recording rec;
    rec.rows = rows;
    rec.cols = cols;
    rec.raw = std::move(raw);
    rec.missing_value = s.missing_value;
    rec.sensor_to_world.x = s.x;
    rec.sensor_to_world.z = s.z;
    rec.scan.y_spacing_mm = s.y.scale;
    rec.row_info.resize(rows);
    for (int r = 0; r < rows; ++r) rec.row_info[r].y_mm = s.y.apply(r);
    rec.pickcell_version = kVersion;
    return rec;
}

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& path,
                             const std::string& where) {
    if (!j.is_object() || !j.contains(key)) {
        throw FileError(path, "SICK JSON: missing '" + where + key + "'");
    }
    return j.at(key);
}

double number(const nlohmann::json& j, const char* key, const std::string& path,
              const std::string& where) {
    const nlohmann::json& v = member(j, key, path, where);
    if (!v.is_number()) throw FileError(path, "SICK JSON: '" + where + key + "' is not a number");
    return v.get<double>();
}

}  // namespace

Recording heightMapRecording(const std::string& path, const HeightMapScale& scale) {
    if (!fs::is_regular_file(path)) throw FileError(path, "no such file");
    const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (img.empty())
        throw FileError(path, "cannot decode image (corrupt, truncated or unsupported)");
    if (img.type() != CV_16UC1) {
        throw FileError(path, "height map must be a 16-bit single-channel PNG or PGM");
    }
    std::vector<uint16_t> raw(static_cast<std::size_t>(img.rows) * img.cols);
    for (int r = 0; r < img.rows; ++r) {
        const uint16_t* src = img.ptr<uint16_t>(r);
        std::copy(src, src + img.cols, raw.begin() + static_cast<std::ptrdiff_t>(r) * img.cols);
    }
    return heightMapAsRecording(img.rows, img.cols, std::move(raw), scale);
}

RangeMap loadHeightMapImage(const std::string& path, const HeightMapScale& scale) {
    return toRangeMap(heightMapRecording(path, scale));
}

Recording loadSickJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw FileError(path, std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_array()) throw FileError(path, "SICK JSON: top level is not a list of elements");

    const nlohmann::json* image = nullptr;
    const nlohmann::json* sensor = nullptr;
    for (const nlohmann::json& e : doc) {
        if (!e.is_object() || !e.contains("class") || !e.contains("data")) continue;
        if (e["class"] == "Image" && !image && e["data"].contains("Data") &&
            e["data"]["Data"].value("ImageType", "") == "uint16") {
            image = &e["data"];
        } else if (e["class"] == "SensorData" && !sensor) {
            sensor = &e["data"];
        }
    }
    if (!image) throw FileError(path, "SICK JSON: no uint16 'Image' element (no height map)");

    const nlohmann::json& px = member(*image, "PixelSize", path, "");
    const nlohmann::json& origin = member(*image, "Origin", path, "");
    const nlohmann::json& data = member(*image, "Data", path, "");
    const nlohmann::json& pixels = member(data, "Pixels", path, "Data.");
    const int cols = static_cast<int>(number(data, "Width", path, "Data."));
    const int rows = static_cast<int>(number(data, "Height", path, "Data."));
    if (rows <= 0 || cols <= 0) throw FileError(path, "SICK JSON: Width and Height must be > 0");
    if (number(pixels, "elemSz", path, "Data.Pixels.") != 2) {
        throw FileError(path, "SICK JSON: height map elements are not 2 bytes");
    }
    const std::string endian = member(pixels, "endian", path, "Data.Pixels.").get<std::string>();
    const nlohmann::json& b64 = member(pixels, "data", path, "Data.Pixels.");
    if (!b64.is_string()) throw FileError(path, "SICK JSON: 'Data.Pixels.data' is not a string");
    const auto bytes = decodeBase64(b64.get<std::string>());
    if (!bytes) throw FileError(path, "SICK JSON: pixel data is not valid base64");
    const std::size_t n = static_cast<std::size_t>(rows) * cols;
    if (bytes->size() != 2 * n) {
        throw FileError(path, "SICK JSON: pixel data holds " + std::to_string(bytes->size()) +
                                  " bytes, Width x Height x 2 = " + std::to_string(2 * n));
    }
    std::vector<uint16_t> raw(n);
    const bool big = endian == "big";
    for (std::size_t i = 0; i < n; ++i) {
        const uint8_t a = (*bytes)[2 * i], b = (*bytes)[2 * i + 1];
        raw[i] = big ? static_cast<uint16_t>(a << 8 | b) : static_cast<uint16_t>(b << 8 | a);
    }

    HeightMapScale s;
    s.x = {number(px, "x", path, "PixelSize."), number(origin, "x", path, "Origin.")};
    s.y = {number(px, "y", path, "PixelSize."), number(origin, "y", path, "Origin.")};
    s.z = {number(px, "z", path, "PixelSize."), number(origin, "z", path, "Origin.")};
    s.missing_value = 0;  // HandleZeroPixels "MissingData": 0 = no data
    Recording rec = heightMapAsRecording(rows, cols, std::move(raw), s);
    rec.camera.vendor = "SICK";
    rec.camera.model = "AppEngine image JSON";
    rec.scan.trigger = "encoder";

    // Per-profile encoder counts, when the SensorData element carries them.
    if (sensor && sensor->contains("MetaData")) {
        const nlohmann::json& content = (*sensor)["MetaData"]["data"]["Content"];
        for (const nlohmann::json& item : content) {
            if (item.value("Key", "") != "EncoderValue" || !item["Value"].is_array()) continue;
            if (item["Value"].size() == static_cast<std::size_t>(rows)) {
                for (int r = 0; r < rows; ++r)
                    rec.row_info[r].encoder = item["Value"][r].get<int64_t>();
            }
        }
    }
    return rec;
}

RangeMap loadRangeMap(const std::string& path, double unit_to_mm) {
    if (fs::is_directory(path)) return toRangeMap(loadRecording(path));
    const std::string ext = lowerCaseExtension(path);
    if (ext == ".pcd") return loadOrganisedPcd(path, unit_to_mm);
    if (ext == ".json") return toRangeMap(loadSickJson(path));
    if (!fs::exists(path)) throw FileError(path, "no such file or recording");
    throw FileError(path,
                    "unknown kind of range data (expected a recording folder, .pcd or "
                    "SICK .json; height-map images need their scale, see 'pickcell export')");
}

}  // namespace pickcell
