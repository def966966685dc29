#pragma once
// Params of the segmentation stages (method.md §2-3), one struct per stage,
// each mirrored by one section of cell.yaml.
#include <string>

namespace pickcell {

// `plate`: which cells belong to the plate (method.md §2).
struct PlateParams {
    std::string method = "plane";  // zmax: the paper's threshold; plane: fitted plane + margin
    double margin_mm = 0.5;        // cells within this height above the model are plate
    double inlier_mm = 0.3;        // plane fit: residual of an inlier

    template <class V>
    void visit(V& v) {
        v.choice("method", method, "zmax: paper's z_max threshold; plane: robust fitted plane",
                 {"zmax", "plane"});
        v.number("margin_mm", margin_mm, "height above the plate model still counted as plate",
                 0.0, 100.0, "mm");
        v.number("inlier_mm", inlier_mm, "plane fit: largest residual of an inlier", 0.001, 10.0,
                 "mm");
    }
};

// `filter`: statistical filter of sparse transition points (method.md §3.1).
struct FilterParams {
    bool enabled = true;
    int neighbours = 20;        // n nearest neighbours for d_mean
    double alpha = 0.05;        // keep d_mean <= mu + alpha * sigma
    int histogram_bins = 256;   // bins of the d_mean histogram

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "run the statistical filter");
        v.number("neighbours", neighbours, "n nearest neighbours for the mean distance", 1, 200,
                 "points");
        v.number("alpha", alpha, "keep points with d_mean <= mu + alpha * sigma", 0.0, 100.0, "");
        v.number("histogram_bins", histogram_bins, "bins of the d_mean histogram", 8, 65536, "");
    }
};

// `clustering`: Euclidean clustering, RBNN / g-RBNN (method.md §3.2).
struct ClusteringParams {
    double distance_mm = 1.0;  // d_ThE: cells closer than this are in one cluster
    int min_points = 200;      // smaller clusters are noise
    double scale_x = 1.0;      // g-RBNN: per-axis scale of the distance (1 = Euclidean)
    double scale_y = 1.0;
    double scale_z = 1.0;

    template <class V>
    void visit(V& v) {
        v.number("distance_mm", distance_mm, "d_ThE: points closer than this join one cluster",
                 0.001, 1000.0, "mm");
        v.number("min_points", min_points, "clusters with fewer points are noise", 1, 100000000,
                 "points");
        v.number("scale_x", scale_x, "g-RBNN: weight of x in the distance", 0.001, 1000.0, "");
        v.number("scale_y", scale_y, "g-RBNN: weight of y in the distance", 0.001, 1000.0, "");
        v.number("scale_z", scale_z, "g-RBNN: weight of z in the distance", 0.001, 1000.0, "");
    }
};

// `selection`: drop clusters occluded by others (method.md §3.3).
struct SelectionParams {
    bool enabled = true;
    int min_overlap_points = 1;  // points each cluster needs in the overlap to compare heights

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "remove clusters that lie under another cluster");
        v.number("min_overlap_points", min_overlap_points,
                 "points each cluster needs in the overlap region to be compared", 1, 1000000,
                 "points");
    }
};

}  // namespace pickcell
