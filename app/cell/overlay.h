#pragma once
// overlay.png: what the cell saw and what it decided, for the operator.
// The range map as a height image; picked clusters in colour, clusters that
// give no pick hatched in red (occluded by another cluster, covered by another
// surface, at the scan's edge, or the same part as another cluster: kOccluded),
// unassigned clusters tinted grey; every pick numbered with its x (red), y
// (green) and z (blue) axes drawn in the image.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "core/range_map.h"

namespace pickcell {

struct OverlayCluster {
    CellIndices cells;
    // kOccluded: no pick for any reason but "unassigned" (see above).
    enum class State { kPicked, kUnassigned, kOccluded } state = State::kUnassigned;
};

struct OverlayPick {
    int number = 0;
    Eigen::Isometry3d T_world_part = Eigen::Isometry3d::Identity();
};

// BGR image, one pixel per cell (scaled up for small maps), with a legend.
cv::Mat renderOverlay(const RangeMap& map, const std::vector<OverlayCluster>& clusters,
                      const std::vector<OverlayPick>& picks, double axis_length_mm = 10.0);

// (col, row) of a world point on the map's grid; the row follows the rows'
// recorded y (stage ramps), the column the nominal x grid.
cv::Point2d worldToPixel(const RangeMap& map, const Eigen::Vector3d& p_world);

}  // namespace pickcell
