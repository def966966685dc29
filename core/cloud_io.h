#pragma once
// Conversions and files at the edges of pickcell: PCL clouds, OpenCV images,
// PCD / PLY / height-map / SICK JSON files. Stages never see these types.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/range_map.h"
#include "core/recording.h"

namespace pickcell {

// Organised cloud (width = cols, height = rows), NaN cells kept; is_dense false.
pcl::PointCloud<pcl::PointXYZ> toPcl(const RangeMap& map);
pcl::PointCloud<pcl::PointXYZ> toPcl(const RangeMap& map, const CellIndices& cells);  // unorganised
// From an organised cloud; unit_to_mm scales the coordinates (1000 for metres).
// The nominal grid is estimated from the data (median neighbour spacing).
RangeMap fromPcl(const pcl::PointCloud<pcl::PointXYZ>& cloud, double unit_to_mm = 1.0);

// z of every cell as CV_32FC1 (NaN = missing), rows x cols.
cv::Mat zImage(const RangeMap& map);

// Median spacing of horizontally / vertically adjacent valid cells, written
// into map.grid (origin from the first valid cell). For clouds of unknown
// geometry; leaves spacing 0 when no neighbours exist.
void estimateGrid(RangeMap& map);

// --- import -----------------------------------------------------------------

// Any PCD with x, y, z (ascii, binary or binary_compressed), organised or not,
// validated before PCL parses it. Throws FileError naming the problem.
pcl::PointCloud<pcl::PointXYZ> loadPcdCloud(const std::string& path);

// Organised PCD (ascii, binary or binary_compressed, as PCL writes them).
// Throws FileError if the file is unreadable, corrupt, truncated or unorganised.
RangeMap loadOrganisedPcd(const std::string& path, double unit_to_mm = 1.0);

// Plain 16-bit height map (PNG or PGM): cell (r, c, v) ->
// (x.apply(c), y.apply(r), z.apply(v)); v == missing_value means no data.
struct HeightMapScale {
    LinearAxis x;
    LinearAxis y;
    LinearAxis z;
    uint16_t missing_value = 0;
};
RangeMap loadHeightMapImage(const std::string& path, const HeightMapScale& scale);
// The same, returned as a Recording (raw values kept) so it can be re-saved.
Recording heightMapRecording(const std::string& path, const HeightMapScale& scale);

// SICK AppEngine image JSON (first uint16 "Image" element; encoder values of a
// following SensorData element become the rows' encoder counts).
Recording loadSickJson(const std::string& path);

// Any supported source, by its kind: a recording folder, .pcd, .json (SICK).
// unit_to_mm applies to PCD only.
RangeMap loadRangeMap(const std::string& path, double unit_to_mm = 1.0);

// The file's extension in lower case, with its dot (".pcd"), or "".
std::string lowerCaseExtension(const std::string& path);

// --- export -----------------------------------------------------------------

// Organised binary PCD (width x height, NaN kept), openable in pcl_viewer.
void savePcd(const RangeMap& map, const std::string& path);

// Binary PLY with per-vertex colour. With no clusters every valid cell is
// written, coloured by height; otherwise the cells of each cluster, one
// distinct colour per cluster.
void savePly(const RangeMap& map, const std::vector<CellIndices>& clusters,
             const std::string& path);

// A distinct, reproducible colour for cluster k (golden-angle hue walk).
cv::Vec3b clusterColour(int k);

}  // namespace pickcell
