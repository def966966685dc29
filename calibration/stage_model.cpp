#include "calibration/stage_model.h"

#include <cmath>

namespace pickcell {

bool StageModel::isValid(std::string* error) const {
    std::string e;
    if (source == Source::kEncoder &&
        !(std::isfinite(encoder_resolution_mm) && encoder_resolution_mm != 0.0)) {
        e = "encoder stage model needs a finite, non-zero encoder resolution (mm/count)";
    } else if (source == Source::kConstantSpeed && !std::isfinite(speed_mm_s)) {
        e = "constant-speed stage model needs a finite speed (mm/s)";
    } else if (!std::isfinite(y_origin_mm)) {
        e = "stage y origin must be finite";
    }
    if (error) *error = e;
    return e.empty();
}

void applyStageModel(const StageModel& model, std::vector<RowInfo>& rows) {
    if (rows.empty()) return;
    const double t0 = rows.front().timestamp_s;
    for (RowInfo& r : rows) {
        r.y_mm =
            model.source == StageModel::Source::kEncoder
                ? model.y_origin_mm + model.encoder_resolution_mm * static_cast<double>(r.encoder)
                : model.y_origin_mm + model.speed_mm_s * (r.timestamp_s - t0);
    }
}

double meanYSpacing(const std::vector<RowInfo>& rows) {
    if (rows.size() < 2) return 0.0;
    return (rows.back().y_mm - rows.front().y_mm) / static_cast<double>(rows.size() - 1);
}

}  // namespace pickcell
