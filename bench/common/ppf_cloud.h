#pragma once
// The input OpenCV's ppf_match_3d takes: N x 6 float rows (x y z nx ny nz).
#include <opencv2/core.hpp>

#include "matching/cluster_view.h"

namespace pickcell::bench {

// The view's cells that have a normal, on every `stride`-th row and column:
// counted from the view's own corner, or with `on_map_grid` from the corner of
// the map the view was cut from (a scene's decimation then does not depend on
// where each view starts).
inline cv::Mat toPpfCloud(const ClusterView& v, int stride, bool on_map_grid = false) {
    const int row0 = on_map_grid ? v.row0 : 0, col0 = on_map_grid ? v.col0 : 0;
    cv::Mat out(0, 6, CV_32F);
    for (std::size_t i = 0; i < v.points.size(); ++i) {
        const int r = row0 + static_cast<int>(i) / v.cols;
        const int c = col0 + static_cast<int>(i) % v.cols;
        if (r % stride || c % stride) continue;
        if (!v.valid(static_cast<int>(i)) || std::isnan(v.normals[i].x())) continue;
        const Eigen::Vector3f& p = v.points[i];
        const Eigen::Vector3f& n = v.normals[i];
        const float row[6] = {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()};
        out.push_back(cv::Mat(1, 6, CV_32F, const_cast<float*>(row)));
    }
    return out;
}

}  // namespace pickcell::bench
