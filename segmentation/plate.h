#pragma once
// Plate model and plate subtraction (method.md §2).
//
// The paper thresholds every later scan at z_max of the empty-plate scan. A
// tilted or bowed plate makes z_max as high as its highest corner, so the
// default model is a plane n·p = d fitted robustly (RANSAC over 3-cell
// hypotheses, then least squares on the inliers) with the normal pointing up;
// a cell is plate when its height above the plane, n·p - d, is <= margin.
#include <string>

#include "core/range_map.h"
#include "segmentation/segmentation_params.h"

namespace pickcell {

struct PlateModel {
    std::string method = "plane";        // zmax | plane
    double z_max_mm = 0.0;               // highest valid z of the empty scan
    double normal[3] = {0.0, 0.0, 1.0};  // unit normal of the plane, normal[2] > 0
    double offset_mm = 0.0;              // d in n·p = d
    double rms_mm = 0.0;                 // RMS residual of the inliers (plane) or 0
    int inliers = 0;                     // cells used for the final fit
    int valid_cells = 0;                 // valid cells of the empty scan

    // Height of p above the model's reference: n·p - d (plane) or z - z_max (zmax).
    double height(const Point3f& p) const;
};

struct PlateFit {
    bool ok = false;
    std::string message = "fitPlate was not called";
    PlateModel model;
};

// Fits the model to an empty-plate scan. Fails (ok = false) with too few valid
// cells or, for the plane, when fewer than min_inlier_ratio of them are inliers.
PlateFit fitPlate(const RangeMap& empty_plate, const PlateParams& params);

struct PlateSubtraction {
    bool ok = false;
    std::string message = "subtractPlate was not called";
    CellIndices object_cells;  // valid cells with height > margin, row-major
    int plate_cells = 0;       // valid cells with height <= margin
};

// Splits the valid cells of a scan into plate and object cells.
PlateSubtraction subtractPlate(const RangeMap& scan, const PlateModel& model,
                               const PlateParams& params);

// Small YAML file (atomic write). load throws FileError naming the file and
// the problem (unreadable, not YAML, missing or non-numeric key, bad normal).
void savePlateModel(const PlateModel& model, const std::string& path);
PlateModel loadPlateModel(const std::string& path);

}  // namespace pickcell
