#include "matching/disparity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace pickcell {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr long kMaxCells = 1L << 24;  // a pose this far off has no usable DM anyway

// An empty template cell with at least this many of its 8 neighbours filled
// is a sampling hole, filled with their mean. A template grid turned against
// the scene's (and scene rows closer than the template's, where the scan
// speeds up) leaves a lattice of holes with 4 filled neighbours each: at 5,
// a T part on its side kept 11 % of its footprint empty (OF 89 instead of
// 99). Outside a straight or diagonal edge a cell has 3 at most.
constexpr int kMinFillNeighbours = 4;
// Rounds of hidden-point removal after the first (hideUnderNeighbours): a
// patch of hidden points loses a ring a round.
constexpr int kHiddenPasses = 3;

struct Projected {
    int row, col;
    float z;
};

// Filled cells of the 3 x 3 block of raster z (cols wide) around the empty
// cell i, which is not on the raster's border; mean = their mean height.
int filledAround(const std::vector<float>& z, std::size_t i, int cols, float& mean) {
    int k = 0;
    float sum = 0.0f;
    for (int dr = -1; dr <= 1; ++dr) {
        const float* row = &z[i + static_cast<std::ptrdiff_t>(dr) * cols - 1];
        for (int dc = 0; dc < 3; ++dc) {
            if (!std::isnan(row[dc])) sum += row[dc], ++k;
        }
    }
    if (k > 0) mean = sum / k;
    return k;
}

// Empties the cells of raster z (rows x cols) that lie farther from the
// sensor than most of their filled 8 neighbours (at least
// kMinFillNeighbours of them) by more than step_mm: a point of a wall or of
// a lower face that the template's own top hides, in a cell where that top's
// sample is missing. Beside a true step a cell has at most 3 neighbours on
// the upper side. Hidden points can lie side by side (a patch of a lower
// face): once some are emptied, their neighbours are looked at again, for
// kHiddenPasses rounds.
void hideUnderNeighbours(std::vector<float>& z, int rows, int cols, float toward, float step_mm,
                         std::vector<std::size_t>& emptied) {
    // First round: most neighbours higher; later rounds, beside emptied
    // cells: at least half (a patch's inner cells keep as many of its own
    // points around them as of the top).
    auto isHidden = [&](std::size_t i, bool beside_hidden) {
        const float lowest_over = toward * z[i] + step_mm;
        int filled = -1, over = 0;  // -1: the cell itself is counted below, never over
        for (int dr = -1; dr <= 1; ++dr) {
            const float* row = &z[i + static_cast<std::ptrdiff_t>(dr) * cols - 1];
            for (int dc = 0; dc < 3; ++dc) {
                if (std::isnan(row[dc])) continue;
                ++filled;
                over += toward * row[dc] > lowest_over;
            }
        }
        return filled >= kMinFillNeighbours && 2 * over + (beside_hidden ? 1 : 0) > filled;
    };
    auto inner = [&](int r, int c) { return r > 0 && c > 0 && r + 1 < rows && c + 1 < cols; };
    thread_local std::vector<std::size_t> hidden, next;
    hidden.clear();
    emptied.clear();
    for (int r = 1; r + 1 < rows; ++r) {
        for (int c = 1; c + 1 < cols; ++c) {
            const std::size_t i = static_cast<std::size_t>(r) * cols + c;
            if (!std::isnan(z[i]) && isHidden(i, false)) hidden.push_back(i);
        }
    }
    for (int pass = 0; !hidden.empty(); ++pass) {
        for (std::size_t i : hidden) z[i] = kNaN;
        emptied.insert(emptied.end(), hidden.begin(), hidden.end());
        if (pass == kHiddenPasses) break;
        next.clear();
        for (std::size_t i : hidden) {
            const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
            for (int dr = -1; dr <= 1; ++dr) {
                for (int dc = -1; dc <= 1; ++dc) {
                    if (!inner(r + dr, c + dc)) continue;
                    const std::size_t n = static_cast<std::size_t>(r + dr) * cols + c + dc;
                    if (!std::isnan(z[n]) && isHidden(n, true)) next.push_back(n);
                }
            }
        }
        std::swap(hidden, next);
    }
}

// Fills the emptied cells that the hole filling left empty (a patch's inner
// cells have few filled neighbours before its rim is filled) from the filled
// raster, the patch's rim first, one ring a round.
void refillEmptied(std::vector<float>& filled, int cols, const std::vector<std::size_t>& emptied) {
    for (int round = 0; round < kHiddenPasses; ++round) {
        bool any = false;
        for (std::size_t i : emptied) {
            float mean = 0.0f;
            if (!std::isnan(filled[i]) || filledAround(filled, i, cols, mean) < kMinFillNeighbours)
                continue;
            filled[i] = mean;
            any = true;
        }
        if (!any) break;
    }
}

}  // namespace

DisparityMap computeDisparity(const std::vector<Eigen::Vector3f>& template_points,
                              const Eigen::Isometry3d& T_world_part, const ClusterView& cluster) {
    DisparityMap dm;
    if (!cluster.ok) {
        dm.message = "cluster view is not usable";
        return dm;
    }
    // Union footprint, in scene cells.
    int r_min = std::numeric_limits<int>::max(), c_min = r_min;
    int r_max = std::numeric_limits<int>::min(), c_max = r_max;
    auto grow = [&](int r, int c) {
        r_min = std::min(r_min, r), r_max = std::max(r_max, r);
        c_min = std::min(c_min, c), c_max = std::max(c_max, c);
    };
    if (!cluster.cells_box.empty()) {
        grow(cluster.cells_box.row_min, cluster.cells_box.col_min);
        grow(cluster.cells_box.row_max, cluster.cells_box.col_max);
    }
    // Working rasters, reused between calls (core/scratch.h): an alignment
    // computes up to three disparity maps, and fresh pages cost more than the
    // raster.
    thread_local std::vector<Projected> proj;
    thread_local std::vector<float> tz, filled;
    proj.clear();
    proj.reserve(template_points.size());
    for (const Eigen::Vector3f& p : template_points) {
        const Eigen::Vector3d q = T_world_part * p.cast<double>();
        int r, c;
        if (!cluster.projection.cell(q, &r, &c)) continue;
        proj.push_back({r, c, static_cast<float>(q.z())});
        grow(r, c);
    }
    if (r_min > r_max) {
        dm.message = "empty footprint";
        return dm;
    }
    if (static_cast<long>(r_max - r_min + 1) * (c_max - c_min + 1) > kMaxCells) {
        dm.message = "footprint too large";
        return dm;
    }
    dm.row0 = r_min, dm.col0 = c_min;
    dm.rows = r_max - r_min + 1, dm.cols = c_max - c_min + 1;
    const int rows = dm.rows, cols = dm.cols;
    const std::size_t n = static_cast<std::size_t>(rows) * cols;

    // Template raster: the point nearest the sensor wins a cell.
    const float toward = static_cast<float>(cluster.projection.towardSensor());
    tz.assign(n, kNaN);
    for (const Projected& p : proj) {
        float& z = tz[(p.row - dm.row0) * cols + (p.col - dm.col0)];
        if (std::isnan(z) || toward * (p.z - z) > 0.0f) z = p.z;
    }
    thread_local std::vector<std::size_t> emptied;
    emptied.clear();
    if (cluster.hidden_step_mm > 0.0) {
        hideUnderNeighbours(tz, rows, cols, toward, static_cast<float>(cluster.hidden_step_mm),
                            emptied);
    }
    filled = tz;
    for (int r = 1; r + 1 < rows; ++r) {
        for (int c = 1; c + 1 < cols; ++c) {
            const std::size_t i = static_cast<std::size_t>(r) * cols + c;
            if (!std::isnan(tz[i])) continue;
            float mean = 0.0f;
            if (filledAround(tz, i, cols, mean) >= kMinFillNeighbours) filled[i] = mean;
        }
    }
    refillEmptied(filled, cols, emptied);

    const RangeMap* scene = cluster.scene;
    const float join_mm = static_cast<float>(cluster.join_tolerance_mm);
    const bool joins = scene != nullptr && join_mm > 0.0f;
    dm.dz.assign(n, kNaN);
    dm.cells.assign(n, DisparityMap::Cell::kNeither);
    double ss = 0.0;
    for (int r = 0; r < rows; ++r) {
        // The cluster window's part of this row: columns [c_lo, c_hi) of the map.
        const int wr = dm.row0 + r - cluster.row0;
        const bool in_window = wr >= 0 && wr < cluster.rows;
        const int c_lo = in_window ? std::clamp(cluster.col0 - dm.col0, 0, cols) : cols;
        const int c_hi =
            in_window ? std::clamp(cluster.col0 + cluster.cols - dm.col0, c_lo, cols) : cols;
        const Eigen::Vector3f* window_row =
            in_window ? &cluster.points[static_cast<std::size_t>(wr) * cluster.cols] : nullptr;
        const int sr = dm.row0 + r;
        const bool scene_row = joins && sr >= 0 && sr < scene->rows();
        for (int c = 0; c < cols; ++c) {
            const std::size_t i = static_cast<std::size_t>(r) * cols + c;
            float z_c = kNaN;
            if (c >= c_lo && c < c_hi) z_c = window_row[dm.col0 + c - cluster.col0].z();
            bool has_c = !std::isnan(z_c);
            const bool has_t = !std::isnan(filled[i]);
            if (!has_c && has_t && scene_row) {
                // The rest of a part that segmentation split at a wall (a step
                // higher than d_ThE): a scene surface where the template
                // predicts one, at its height, is the part, not missing.
                const int sc = dm.col0 + c;
                if (sc >= 0 && sc < scene->cols()) {
                    const Point3f& q = scene->at(sr, sc);
                    if (q.valid() && std::abs(filled[i] - q.z) <= join_mm) {
                        has_c = true;
                        z_c = q.z;
                    }
                }
            }
            if (has_c && has_t) {
                dm.dz[i] = filled[i] - z_c;
                dm.cells[i] = DisparityMap::Cell::kBoth;
                ss += double(dm.dz[i]) * dm.dz[i];
                ++dm.n_valid;
            } else if (has_c || has_t) {
                dm.cells[i] =
                    has_t ? DisparityMap::Cell::kTemplateOnly : DisparityMap::Cell::kClusterOnly;
                ++dm.n_inf;
            } else {
                ++dm.n_nan;
            }
        }
    }
    // A pose far off can make a footprint of up to kMaxCells: its rasters are
    // not kept for the thread's life.
    constexpr std::size_t kKeptCells = std::size_t{1} << 21;
    if (n > kKeptCells) {
        std::vector<float>().swap(tz);
        std::vector<float>().swap(filled);
        std::vector<Projected>().swap(proj);
    }
    const double denominator = static_cast<double>(n) - dm.n_nan;  // W*H - N_NaN = N_A + N_Inf
    dm.overlap_percent = denominator > 0 ? 100.0 * (1.0 - dm.n_inf / denominator) : 0.0;  // (3)
    if (dm.n_valid > 0) dm.error_mm = std::sqrt(ss / dm.n_valid);                         // (4)
    dm.ok = dm.n_valid > 0;
    dm.message = dm.ok ? "ok" : "template and cluster do not overlap";
    return dm;
}

cv::Mat disparityImage(const DisparityMap& dm, double range_mm) {
    if (range_mm <= 0.0) {
        for (float z : dm.dz) {
            if (!std::isnan(z)) range_mm = std::max(range_mm, double(std::abs(z)));
        }
        range_mm = std::max(range_mm, 1e-3);
    }
    // Scale each cell to >= 2 pixels so small maps stay readable; bar on the right.
    const int s = std::max(1, 400 / std::max(1, std::max(dm.rows, dm.cols)));
    const int h = std::max(dm.rows * s, 200), bar_x = dm.cols * s + 10, width = bar_x + 90;
    cv::Mat image(h, width, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::Mat ramp(256, 1, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
    cv::Mat lut;
    cv::applyColorMap(ramp, lut, cv::COLORMAP_JET);
    auto colour = [&](double dz) {
        const double f = std::clamp((dz + range_mm) / (2 * range_mm), 0.0, 1.0);
        return lut.at<cv::Vec3b>(static_cast<int>(std::lround(f * 255)));
    };
    for (int r = 0; r < dm.rows; ++r) {
        for (int c = 0; c < dm.cols; ++c) {
            const std::size_t i = static_cast<std::size_t>(r) * dm.cols + c;
            cv::Vec3b v(0, 0, 0);
            if (dm.cells[i] == DisparityMap::Cell::kBoth) v = colour(dm.dz[i]);
            if (dm.cells[i] == DisparityMap::Cell::kTemplateOnly) v = cv::Vec3b(200, 200, 200);
            if (dm.cells[i] == DisparityMap::Cell::kClusterOnly) v = cv::Vec3b(110, 110, 110);
            image(cv::Rect(c * s, r * s, s, s)).setTo(cv::Scalar(v[0], v[1], v[2]));
        }
    }
    const int top = 10, bottom = h - 10;
    for (int y = top; y <= bottom; ++y) {  // +range at the top
        const double dz = range_mm - 2 * range_mm * (y - top) / double(bottom - top);
        const cv::Vec3b v = colour(dz);
        cv::line(image, {bar_x, y}, {bar_x + 15, y}, cv::Scalar(v[0], v[1], v[2]));
    }
    for (int k = 0; k <= 4; ++k) {
        const int y = top + (bottom - top) * k / 4;
        char label[32];
        std::snprintf(label, sizeof label, "%+.3f mm", range_mm * (1 - k / 2.0));
        cv::putText(image, label, {bar_x + 18, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                    cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    return image;
}

void writeDisparityPng(const DisparityMap& dm, const std::string& path, double range_mm) {
    bool written = false;
    try {
        written = cv::imwrite(path, disparityImage(dm, range_mm));
    } catch (const cv::Exception& e) {
        throw FileError(path, e.what());
    }
    if (!written) throw FileError(path, "could not write the PNG");
}

}  // namespace pickcell
