// PCL and PLY side of core/cloud_io.h.
#include "core/cloud_io.h"

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace pickcell {
namespace {

double median(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// PCL prints its own errors to stderr; pickcell reports them itself.
struct QuietPcl {
    pcl::console::VERBOSITY_LEVEL old = pcl::console::getVerbosityLevel();
    QuietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
    ~QuietPcl() { pcl::console::setVerbosityLevel(old); }
};

}  // namespace

pcl::PointCloud<pcl::PointXYZ> toPcl(const RangeMap& map) {
    pcl::PointCloud<pcl::PointXYZ> cloud(static_cast<uint32_t>(map.cols()),
                                         static_cast<uint32_t>(map.rows()));
    for (std::size_t i = 0; i < map.size(); ++i) {
        const Point3f& p = map.cells()[i];
        cloud[i] = pcl::PointXYZ(p.x, p.y, p.z);
    }
    cloud.is_dense = countValid(map) == map.size();
    return cloud;
}

pcl::PointCloud<pcl::PointXYZ> toPcl(const RangeMap& map, const CellIndices& cells) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.reserve(cells.size());
    for (CellIndex i : cells) cloud.push_back(pcl::PointXYZ(map[i].x, map[i].y, map[i].z));
    return cloud;
}

void estimateGrid(RangeMap& map) {
    std::vector<double> dx, dy;
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const Point3f& p = map.at(r, c);
            if (!p.valid()) continue;
            if (c + 1 < map.cols() && map.at(r, c + 1).valid())
                dx.push_back(map.at(r, c + 1).x - p.x);
            if (r + 1 < map.rows() && map.at(r + 1, c).valid())
                dy.push_back(map.at(r + 1, c).y - p.y);
        }
    }
    map.grid.x_spacing_mm = median(dx);
    map.grid.y_spacing_mm = median(dy);
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            if (!map.at(r, c).valid()) continue;
            map.grid.x_origin_mm = map.at(r, c).x - c * map.grid.x_spacing_mm;
            map.grid.y_origin_mm = map.at(r, c).y - r * map.grid.y_spacing_mm;
            r = map.rows();
            break;
        }
    }
    for (int r = 0; r < map.rows(); ++r) {
        map.row_info[r].y_mm = map.grid.y_origin_mm + r * map.grid.y_spacing_mm;
    }
}

RangeMap fromPcl(const pcl::PointCloud<pcl::PointXYZ>& cloud, double unit_to_mm) {
    RangeMap map(static_cast<int>(cloud.height), static_cast<int>(cloud.width));
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const pcl::PointXYZ& q = cloud[i];
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
        map.cells()[i] = {static_cast<float>(q.x * unit_to_mm),
                          static_cast<float>(q.y * unit_to_mm),
                          static_cast<float>(q.z * unit_to_mm)};
    }
    estimateGrid(map);
    return map;
}

cv::Mat zImage(const RangeMap& map) {
    cv::Mat img(map.rows(), map.cols(), CV_32FC1);
    for (int r = 0; r < map.rows(); ++r) {
        float* row = img.ptr<float>(r);
        for (int c = 0; c < map.cols(); ++c) row[c] = map.at(r, c).z;
    }
    return img;
}

pcl::PointCloud<pcl::PointXYZ> loadPcdCloud(const std::string& path) {
    if (!std::filesystem::is_regular_file(path)) throw FileError(path, "no such file");
    pcl::PCLPointCloud2 blob;
    {
        QuietPcl quiet;
        pcl::PCDReader reader;
        // PCL's read() dereferences a header it never validated (a file without
        // FIELDS crashes it), so the header is read and checked on its own first.
        int status = -1;
        try {
            Eigen::Vector4f origin;
            Eigen::Quaternionf orientation;
            int version = 0, data_type = 0;
            unsigned int data_idx = 0;
            status =
                reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx);
            if (status == 0 && (blob.fields.empty() || blob.width == 0 || blob.height == 0 ||
                                blob.point_step == 0)) {
                status = -1;
            }
            if (status == 0) status = reader.read(path, blob);
        } catch (const pcl::PCLException&) {
            status = -1;
        }
        if (status < 0) {
            throw FileError(path, "not a readable PCD file (corrupt, truncated or wrong header)");
        }
    }
    if (static_cast<std::size_t>(blob.width) * blob.height * blob.point_step != blob.data.size()) {
        throw FileError(path, "PCD data size does not match its header");
    }
    for (const char* f : {"x", "y", "z"}) {
        if (pcl::getFieldIndex(blob, f) < 0) {
            throw FileError(path, std::string("PCD has no field '") + f + "'");
        }
    }
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    return cloud;
}

RangeMap loadOrganisedPcd(const std::string& path, double unit_to_mm) {
    const pcl::PointCloud<pcl::PointXYZ> cloud = loadPcdCloud(path);
    if (cloud.height <= 1) {
        throw FileError(path, "PCD is not organised (height " + std::to_string(cloud.height) +
                                  "): a range map needs width x height cells");
    }
    return fromPcl(cloud, unit_to_mm);
}

std::string lowerCaseExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

void savePcd(const RangeMap& map, const std::string& path) {
    if (map.empty()) throw FileError(path, "refusing to write an empty range map");
    QuietPcl quiet;
    try {
        if (pcl::io::savePCDFileBinary(path, toPcl(map)) == 0) return;
    } catch (const pcl::PCLException&) {  // PCL throws on open failures, returns < 0 otherwise
    }
    throw FileError(path, "cannot write PCD");
}

cv::Vec3b clusterColour(int k) {
    // Hue walks by the golden angle so neighbouring ids get far-apart colours.
    const int hue = static_cast<int>(std::fmod(k * 137.508, 360.0) / 2.0);  // OpenCV hue 0..180
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 255)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
    return rgb.at<cv::Vec3b>(0, 0);
}

void savePly(const RangeMap& map, const std::vector<CellIndices>& clusters,
             const std::string& path) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    auto add = [&](CellIndex i, const cv::Vec3b& rgb) {
        pcl::PointXYZRGB q(rgb[0], rgb[1], rgb[2]);
        q.x = map[i].x;
        q.y = map[i].y;
        q.z = map[i].z;
        cloud.push_back(q);
    };
    if (clusters.empty()) {
        const CellIndices valid = validCells(map);
        float zmin = std::numeric_limits<float>::max(), zmax = std::numeric_limits<float>::lowest();
        for (CellIndex i : valid) {
            zmin = std::min(zmin, map[i].z);
            zmax = std::max(zmax, map[i].z);
        }
        const float span = zmax > zmin ? zmax - zmin : 1.0f;
        for (CellIndex i : valid) {
            const auto g = static_cast<uint8_t>(40 + 215 * (map[i].z - zmin) / span);
            add(i, cv::Vec3b(g, g, g));
        }
    } else {
        for (std::size_t k = 0; k < clusters.size(); ++k) {
            for (CellIndex i : clusters[k]) add(i, clusterColour(static_cast<int>(k)));
        }
    }
    if (cloud.empty()) throw FileError(path, "nothing to write: no valid points");
    QuietPcl quiet;
    try {
        if (pcl::io::savePLYFileBinary(path, cloud) == 0) return;
    } catch (const pcl::PCLException&) {
    }
    throw FileError(path, "cannot write PLY");
}

}  // namespace pickcell
