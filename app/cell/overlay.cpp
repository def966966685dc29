#include "app/cell/overlay.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/cloud_io.h"

namespace pickcell {
namespace {

// Height image: plate dark, tops bright; missing cells black.
cv::Mat heightImage(const RangeMap& map) {
    float zmin = std::numeric_limits<float>::max(), zmax = std::numeric_limits<float>::lowest();
    for (const Point3f& p : map.cells()) {
        if (!p.valid()) continue;
        zmin = std::min(zmin, p.z);
        zmax = std::max(zmax, p.z);
    }
    const float span = zmax > zmin ? zmax - zmin : 1.0f;
    cv::Mat img(map.rows(), map.cols(), CV_8UC3, cv::Scalar(0, 0, 0));
    for (int r = 0; r < map.rows(); ++r) {
        for (int c = 0; c < map.cols(); ++c) {
            const Point3f& p = map.at(r, c);
            if (!p.valid()) continue;
            const auto g = static_cast<uint8_t>(30 + 200 * (p.z - zmin) / span);
            img.at<cv::Vec3b>(r, c) = cv::Vec3b(g, g, g);
        }
    }
    return img;
}

}  // namespace

cv::Point2d worldToPixel(const RangeMap& map, const Eigen::Vector3d& p) {
    const GridSpec& g = map.grid;
    const double col = g.x_spacing_mm != 0.0 ? (p.x() - g.x_origin_mm) / g.x_spacing_mm : 0.0;
    // Rows: interpolate in the recorded y of the rows (monotonic in a scan).
    double row = 0.0;
    const auto& rows = map.row_info;
    if (rows.size() >= 2) {
        const bool up = rows.back().y_mm >= rows.front().y_mm;
        auto it = std::lower_bound(
            rows.begin(), rows.end(), p.y(),
            [up](const RowInfo& r, double y) { return up ? r.y_mm < y : r.y_mm > y; });
        const std::size_t k = std::clamp<std::size_t>(it - rows.begin(), 1, rows.size() - 1);
        const double y0 = rows[k - 1].y_mm, y1 = rows[k].y_mm;
        row = (k - 1) + (y1 != y0 ? (p.y() - y0) / (y1 - y0) : 0.0);
    }
    return {col, row};
}

cv::Mat renderOverlay(const RangeMap& map, const std::vector<OverlayCluster>& clusters,
                      const std::vector<OverlayPick>& picks, double axis_length_mm) {
    cv::Mat img = heightImage(map);
    int colour_index = 0;
    for (const OverlayCluster& cl : clusters) {
        cv::Vec3b colour;
        if (cl.state == OverlayCluster::State::kPicked) {
            const cv::Vec3b rgb = clusterColour(colour_index++);
            colour = cv::Vec3b(rgb[2], rgb[1], rgb[0]);
        } else if (cl.state == OverlayCluster::State::kOccluded) {
            colour = cv::Vec3b(40, 40, 220);
        } else {
            colour = cv::Vec3b(150, 150, 150);
        }
        for (CellIndex i : cl.cells) {
            const int r = map.rowOf(i), c = map.colOf(i);
            cv::Vec3b& px = img.at<cv::Vec3b>(r, c);
            const bool hatch = cl.state == OverlayCluster::State::kOccluded && ((r + c) / 4) % 2;
            const bool tint = cl.state != OverlayCluster::State::kUnassigned || ((r + c) % 6 == 0);
            if (hatch || !tint) continue;
            for (int k = 0; k < 3; ++k) px[k] = static_cast<uint8_t>((px[k] + 2 * colour[k]) / 3);
        }
    }
    // Small maps are scaled so the numbers stay readable.
    const double scale = std::max(1.0, 900.0 / std::max(map.rows(), map.cols()));
    cv::Mat out;
    cv::resize(img, out, cv::Size(), scale, scale, cv::INTER_NEAREST);
    const int thick = std::max(1, static_cast<int>(out.cols / 600));
    for (const OverlayPick& p : picks) {
        const Eigen::Vector3d o = p.T_world_part.translation();
        const cv::Point2d po = worldToPixel(map, o) * scale;
        const cv::Scalar axis_colour[3] = {{0, 0, 255}, {0, 200, 0}, {255, 80, 0}};
        for (int a = 2; a >= 0; --a) {
            const Eigen::Vector3d tip = o + axis_length_mm * p.T_world_part.linear().col(a);
            cv::arrowedLine(out, po, worldToPixel(map, tip) * scale, axis_colour[a], thick + 1,
                            cv::LINE_AA, 0, 0.2);
        }
        cv::circle(out, po, 4 * thick, cv::Scalar(0, 255, 255), cv::FILLED, cv::LINE_AA);
        const std::string label = std::to_string(p.number);
        cv::putText(out, label, po + cv::Point2d(6 * thick, -6 * thick), cv::FONT_HERSHEY_SIMPLEX,
                    0.6 * thick, cv::Scalar(0, 0, 0), 3 * thick, cv::LINE_AA);
        cv::putText(out, label, po + cv::Point2d(6 * thick, -6 * thick), cv::FONT_HERSHEY_SIMPLEX,
                    0.6 * thick, cv::Scalar(0, 255, 255), thick, cv::LINE_AA);
    }
    // kOccluded stands for every reason but "unassigned" that a cluster gives no
    // pick (pick_cycle.cpp), so the legend names them all.
    const char* legend[] = {
        "red hatch: no pick (occluded, covered, at the edge, same part as another)",
        "colour: picked  grey: unassigned  axes x/y/z = r/g/b"};
    const int line = static_cast<int>(22 * thick);
    for (int k = 0; k < 2; ++k) {
        cv::putText(out, legend[k], cv::Point(8, out.rows - 10 - (1 - k) * line),
                    cv::FONT_HERSHEY_SIMPLEX, 0.45 * thick, cv::Scalar(255, 255, 255), thick,
                    cv::LINE_AA);
    }
    return out;
}

}  // namespace pickcell
