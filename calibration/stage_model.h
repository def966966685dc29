#pragma once
// Row -> y: where the stage was when each profile was taken (method.md §1).
//
// The camera calibration fixes x and z only; y comes from the stage. Two models:
//   encoder:  y_k = y_origin + resolution * encoder_k            (exact under any ramp)
//   constant: y_k = y_origin + speed * (t_k - t_0)               (a stage at constant speed)
// With an encoder, acceleration ramps need no model at all: every profile carries the
// position it was taken at. y_origin is the camera's origin plus the cell's y shift (the
// paper's y-translation compensation).
#include <string>
#include <vector>

#include "core/range_map.h"

namespace pickcell {

struct StageModel {
    enum class Source { kEncoder, kConstantSpeed };
    Source source = Source::kEncoder;
    double encoder_resolution_mm = 0.0;  // mm per encoder count (encoder model)
    double speed_mm_s = 0.0;             // stage speed, mm/s (constant model)
    double y_origin_mm = 0.0;            // y of encoder count 0 / of the first profile, mm

    bool isValid(std::string* error = nullptr) const;
};

// Sets y_mm of every row from its encoder count or timestamp.
void applyStageModel(const StageModel& model, std::vector<RowInfo>& rows);

// Nominal y step per row of a scan, mm (mean over the scan; 0 for fewer than two rows).
double meanYSpacing(const std::vector<RowInfo>& rows);

}  // namespace pickcell
