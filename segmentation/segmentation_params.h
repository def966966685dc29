#pragma once
// Params of the segmentation stages (method.md §2-3), one struct per stage,
// each mirrored by one section of cell.yaml.
#include <string>

namespace pickcell {

// `plate`: which cells belong to the plate (method.md §2).
struct PlateParams {
    std::string method = "plane";   // zmax: the paper's threshold; plane: fitted plane + margin
    double margin_mm = 0.5;         // cells within this height above the model are plate
    double inlier_mm = 0.3;         // plane fit: residual of an inlier
    int ransac_iterations = 200;    // plane fit: random 3-cell hypotheses
    int seed = 1;                   // plane fit: seed of the hypothesis sampler
    double min_inlier_ratio = 0.5;  // plane fit fails below this share of inliers

    template <class V>
    void visit(V& v) {
        v.choice("method", method, "zmax: paper's z_max threshold; plane: robust fitted plane",
                 {"zmax", "plane"});
        v.number("margin_mm", margin_mm, "height above the plate model still counted as plate", 0.0,
                 100.0, "mm");
        v.number("inlier_mm", inlier_mm, "plane fit: largest residual of an inlier", 0.001, 10.0,
                 "mm");
        v.number("ransac_iterations", ransac_iterations, "plane fit: RANSAC hypotheses", 1, 100000,
                 "");
        v.number("seed", seed, "plane fit: seed of the RANSAC sampler (runs are reproducible)", 0,
                 2147483647, "");
        v.number("min_inlier_ratio", min_inlier_ratio,
                 "plane fit: the fit fails if fewer valid cells than this share are inliers", 0.0,
                 1.0, "");
    }
};

// `filter`: statistical filter of sparse transition points (method.md §3.1).
struct FilterParams {
    bool enabled = true;
    int neighbours = 20;         // n nearest neighbours for d_mean
    // keep d_mean <= mu + alpha * sigma. A face tilted steeply away from the
    // sensor has sparse points too (rows 0.15 mm apart in y become several
    // tenths of a mm along it), and at 1 the filter removed such faces whole:
    // a T part standing on its bar, an L bracket leaning 30°, a blob's flank,
    // which restoration gives back only to a cluster within reach. 2 keeps
    // them and still drops the transition points (docs/evaluation.md,
    // "Steep faces and the filter's alpha").
    double alpha = 2.0;
    int histogram_bins = 1024;   // bins of the d_mean histogram
    std::string mu = "peak";     // peak: mode of the histogram; min: lowest d_mean (paper)
    double max_search_mm = 5.0;  // a point with fewer than n neighbours this close is isolated
    int threads = 0;             // worker threads, 0 = all cores (same result for any number)

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "run the statistical filter");
        v.number("neighbours", neighbours, "n nearest neighbours for the mean distance", 1, 200,
                 "points");
        v.number("alpha", alpha, "keep points with d_mean <= mu + alpha * sigma", 0.0, 100.0, "");
        v.number("histogram_bins", histogram_bins, "bins of the d_mean histogram", 8, 65536, "");
        v.choice("mu", mu, "mu of the d_mean histogram: peak (mode) or min (lowest d_mean)",
                 {"peak", "min"});
        v.number("max_search_mm", max_search_mm,
                 "points without n neighbours within this distance are isolated and removed", 0.001,
                 1000.0, "mm");
        v.number("threads", threads, "worker threads, 0 = all cores", 0, 256, "");
    }
};

// `clustering`: Euclidean clustering, RBNN / g-RBNN (method.md §3.2). The distance is
// sqrt((sx dx)^2 + (sy dy)^2 + (sz dz)^2); scales of 1 give the Euclidean distance.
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
    double min_height_mm = 0.5;  // mean z difference below which neither cluster is occluded
    int overlap_margin = 3;      // cells added around the box overlap before comparing heights
    // Two clusters are compared only if they touch on the grid: adjacent, or
    // joined through at most this many cells that are neither plate nor
    // another cluster's (no data: the shadow an upper part casts; object
    // cells no cluster kept). 0 = the paper's rule (every box overlap).
    int max_contact_gap_cells = 255;

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "remove clusters that lie under another cluster");
        v.number("min_overlap_points", min_overlap_points,
                 "points each cluster needs in the overlap region to be compared", 1, 1000000,
                 "points");
        v.number("min_height_mm", min_height_mm,
                 "the lower cluster is occluded only if its mean z in the overlap is lower by more",
                 0.0, 1000.0, "mm");
        v.number("overlap_margin", overlap_margin,
                 "cells added on every side of the box overlap before comparing heights (0 = "
                 "paper; > 0 also catches a part lying wholly inside another's box)",
                 0, 1000, "cells");
        v.number("max_contact_gap_cells", max_contact_gap_cells,
                 "compare only clusters that touch, directly or across at most this many "
                 "no-data or unclustered cells (0 = paper: every box overlap)",
                 0, 255, "cells");
    }
};

// `restoration`: give clusters back the object cells the filter removed (method.md §3.4).
// Unclaimed object cells join the nearest cluster they connect to under the clustering
// distance, one ring of grid neighbours per step (restoration.h has the exact rule).
struct RestorationParams {
    bool enabled = true;
    int max_steps = 50;  // growth steps, one ring of grid 8-neighbours each
    // The object cells no cluster regained, in groups apart from every
    // cluster, become clusters too (the clustering rule, min_points
    // included): the filter takes a steep face for sparse transition points
    // (its points lie farther apart in 3-D than on flat tops), and of a
    // steeply tilted part it can leave no cluster at all (a T at 38 deg, 31 k
    // cells). Off: `eval --scenes 100 --seed 1` on: found 83.5 -> 84.5 %,
    // picks 430 -> 432, false picks 2 -> 2, but selected clusters of
    // covered parts 86 -> 88 and identification 86.0 -> 85.5 % (held out:
    // covered selected 44 -> 51); docs/evaluation.md has the history.
    bool cluster_unclaimed = false;

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "give selected clusters back their unfiltered cells");
        v.number("max_steps", max_steps,
                 "growth steps from the filtered cluster, one ring of grid neighbours each", 1,
                 100000, "steps");
        v.flag("cluster_unclaimed", cluster_unclaimed,
               "cluster the object cells no cluster regained (steep faces the filter removed) "
               "into clusters of their own");
    }
};

// `convexity`: split clusters along concave creases (seed 002, local convexity on
// the grid graph), so touching parts that the distance alone merges separate.
struct ConvexityParams {
    bool enabled = false;
    double max_angle_deg = 15.0;  // normals closer than this never cut (noise)
    int normal_step = 2;          // cells either side used to estimate a normal

    template <class V>
    void visit(V& v) {
        v.flag("enabled", enabled, "split clusters along concave creases (touching parts)");
        v.number("max_angle_deg", max_angle_deg,
                 "a concave edge cuts only if its normals differ by more than this", 0.0, 90.0,
                 "deg");
        v.number("normal_step", normal_step,
                 "normals from the cells this far on either side (larger = smoother)", 1, 20,
                 "cells");
    }
};

}  // namespace pickcell
