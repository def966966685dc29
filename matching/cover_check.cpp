#include "matching/cover_check.h"

#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "core/scratch.h"

namespace pickcell {
namespace {

// A surface, not a speck: at least 3 of the 8 neighbours (a corner has 3) lie within 1 mm of
// the cell. Stray outliers and lone mixed points over a part are no cover.
bool onSurface(const RangeMap& scene, int row, int col) {
    const float z = scene.at(row, col).z;
    int near = 0;
    forEachNeighbour8(scene.index(row, col), scene.rows(), scene.cols(), [&](CellIndex i) {
        const Point3f& q = scene[i];
        near += q.valid() && std::abs(q.z - z) <= 1.0f ? 1 : 0;
    });
    return near >= 3;
}

// True if the cell and its 4-neighbours are all in the footprint (so never
// on the map's border).
bool innerCell(const RangeMap& scene, const FootprintTop& cells, CellIndex i) {
    const int row = scene.rowOf(i), col = scene.colOf(i), cols = scene.cols();
    if (row == 0 || col == 0 || row + 1 == scene.rows() || col + 1 == cols) return false;
    return cells.count(i - 1) && cells.count(i + 1) && cells.count(i - cols) &&
           cells.count(i + cols);
}

// Extent of a footprint's cells, widened by `margin` cells on every side
// (clipped to the map only if clip).
CellBox extent(const RangeMap& scene, const FootprintTop& cells, int margin, bool clip) {
    CellBox b = cells.box();
    if (b.empty()) b = {scene.rows(), -1, scene.cols(), -1};
    b = b.grown(margin);
    if (clip) {
        b.row_min = std::max(0, b.row_min), b.col_min = std::max(0, b.col_min);
        b.row_max = std::min(scene.rows() - 1, b.row_max);
        b.col_max = std::min(scene.cols() - 1, b.col_max);
    }
    return b;
}

// True if the aligned template explains the scene cell i: at the cell or one
// of its 4-neighbours (footprint sampling leaves holes, a steep flank's top
// falls in the next cell) its top lies within margin_mm of the scene's z.
bool explainedAt(const RangeMap& scene, const FootprintTop& top, double up, CellIndex i,
                 double margin_mm) {
    const Point3f& s = scene[i];
    if (!s.valid()) return false;
    const int row = scene.rowOf(i), col = scene.colOf(i), cols = scene.cols();
    const CellIndex around[5] = {i, row > 0 ? i - cols : i, row + 1 < scene.rows() ? i + cols : i,
                                 col > 0 ? i - 1 : i, col + 1 < cols ? i + 1 : i};
    for (CellIndex n : around) {
        const auto it = top.find(n);
        if (it != top.end() && std::abs(up * s.z - it->second) <= margin_mm) return true;
    }
    return false;
}

// A footprint's heights on a dense grid over its extent widened by k cells
// (clipped to the map), each cell holding the extreme (`pick`: the min or
// the max) of the heights within k cells (Chebyshev) of it, `none` where no
// footprint cell is that close: a separable filter, along rows then columns.
struct ExtremeGrid {
    CellBox box;
    int cols = 0;
    std::vector<double> value;
    bool contains(int row, int col) const {
        return row >= box.row_min && row <= box.row_max && col >= box.col_min && col <= box.col_max;
    }
    double at(int row, int col) const {
        return value[static_cast<std::size_t>(row - box.row_min) * cols + (col - box.col_min)];
    }
};

template <class Pick>
ExtremeGrid extremeWithin(const RangeMap& scene, const FootprintTop& top, int k, double none,
                          Pick pick) {
    ExtremeGrid g;
    g.box = extent(scene, top, k, true);
    g.cols = g.box.col_max - g.box.col_min + 1;
    const int rows = g.box.row_max - g.box.row_min + 1, cols = g.cols;
    auto slot = [cols](int r, int c) { return static_cast<std::size_t>(r) * cols + c; };
    // The two working rasters are reused between calls (core/scratch.h): a
    // footprint's box is hundreds of kB, fresh pages every call.
    const std::size_t n = static_cast<std::size_t>(rows) * cols;
    thread_local std::vector<double> at_buffer, along_row_buffer;
    std::vector<double>& at = scratch(at_buffer, n, none);
    std::vector<double>& along_row = scratch(along_row_buffer, n, none);
    for (const auto& [i, h] : top)
        at[slot(scene.rowOf(i) - g.box.row_min, scene.colOf(i) - g.box.col_min)] = h;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            double m = none;
            for (int d = std::max(0, c - k); d <= std::min(cols - 1, c + k); ++d)
                m = pick(m, at[slot(r, d)]);
            along_row[slot(r, c)] = m;
        }
    g.value.assign(at.size(), none);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            for (int d = std::max(0, r - k); d <= std::min(rows - 1, r + k); ++d)
                g.value[slot(r, c)] = pick(g.value[slot(r, c)], along_row[slot(d, c)]);
    return g;
}

// How far (cells) a cluster cell may lie from the aligned template's top and
// still be the part at that height: footprint sampling and the fit's error on
// a part whose scan and model differ a little (a blob's cells 0.7-1.5 mm above
// its aligned model one cell away, within 0.5 mm two cells away; 100 scenes).
constexpr int kOwnReach = 2;

// The aligned template's highest top within kOwnReach cells of each cell
// (extremeWithin), so a lookup costs one read however many cells ask.
class TopNearby {
  public:
    TopNearby(const RangeMap& scene, const FootprintTop& top) : scene_(scene) {
        if (top.empty()) return;
        highest_ = extremeWithin(scene, top, kOwnReach, kNone,
                                 [](double a, double b) { return std::max(a, b); });
    }

    // True if the scene cell lies more than margin_mm above every top near
    // it, or near no top at all.
    bool above(CellIndex i, double up, double margin_mm) const {
        const Point3f& s = scene_[i];
        if (!s.valid()) return false;
        const int row = scene_.rowOf(i), col = scene_.colOf(i);
        if (highest_.value.empty() || !highest_.contains(row, col)) return true;
        return up * s.z > highest_.at(row, col) + margin_mm;
    }

  private:
    static constexpr double kNone = -std::numeric_limits<double>::infinity();
    const RangeMap& scene_;
    ExtremeGrid highest_;
};

// True if the scene cell is the part itself: a cell of the cluster, unless
// it and 3 or more of its 8 neighbours (a surface, not an edge speck) lie
// above the aligned template's top (TopNearby::above). Such a cluster cell is
// not the part, whatever segmentation gave it to: restoration hands a
// cluster every unclaimed object cell in its region, the faces of a part
// lying on it too when the statistical filter removed that part whole, and
// a part touching the cluster's can be one cluster with it.
bool partItself(const RangeMap& scene, const ClusterView& cluster, const TopNearby& top, double up,
                CellIndex i, double margin_mm) {
    const int w = cluster.windowIndex(scene.rowOf(i), scene.colOf(i));
    if (w < 0 || !cluster.valid(w)) return false;
    if (!top.above(i, up, margin_mm)) return true;
    int above = 0;
    forEachNeighbour8(i, scene.rows(), scene.cols(),
                      [&](CellIndex n) { above += top.above(n, up, margin_mm) ? 1 : 0; });
    return above < 3;
}

}  // namespace

bool selfShadowed(const RangeMap& scene, const ClusterView& cluster, const FootprintTop& outline,
                  CellIndex i) {
    const SensorShadows& sensor = cluster.shadows;
    const GridProjection& proj = cluster.projection;
    const auto cell = outline.find(i);
    if (!sensor.modelled || cell == outline.end() || proj.ax == 0.0 || proj.ay == 0.0) return false;
    const double h = cell->second;
    const int row = scene.rowOf(i), col = scene.colOf(i);
    const CellBox box = outline.box();
    auto above = [&](int r, int c, double ray) {
        const auto o = outline.find(scene.index(r, c));
        return o != outline.end() && o->second > ray;
    };
    // The camera ray: k rows toward the camera it has risen k dy cot(angle).
    const int toward_camera = proj.ay * sensor.camera_side > 0 ? 1 : -1;
    const double rise_per_row = sensor.camera_rise / std::abs(proj.ay);
    for (int k = 1; h + k * rise_per_row < outline.highest(); ++k) {
        const int r = row + toward_camera * k;
        if (r < box.row_min || r > box.row_max) break;
        if (above(r, col, h + k * rise_per_row)) return true;
    }
    // The laser ray, from the cell's x to the fan's origin (laser_x, laser_z).
    const double x = (col - proj.bx) / proj.ax, run = std::abs(sensor.laser_x_mm - x);
    if (sensor.laser_z_mm <= h || run == 0.0) return false;
    const int toward_laser = (sensor.laser_x_mm - x) * proj.ax > 0 ? 1 : -1;
    const double dx = 1.0 / std::abs(proj.ax), slope = (sensor.laser_z_mm - h) / run;
    for (int k = 1; k * dx < run && h + k * dx * slope < outline.highest(); ++k) {
        const int c = col + toward_laser * k;
        if (c < box.col_min || c > box.col_max) break;
        if (above(row, c, h + k * dx * slope)) return true;
    }
    return false;
}

FootprintTop::FootprintTop(int scene_cols, const std::vector<Entry>& heights)
    : scene_cols_(std::max(1, scene_cols)) {
    if (heights.empty()) return;
    int r1 = std::numeric_limits<int>::min(), c1 = r1;
    r0_ = c0_ = std::numeric_limits<int>::max();
    for (const auto& [i, h] : heights) {
        const int r = i / scene_cols_, c = i % scene_cols_;
        r0_ = std::min(r0_, r), r1 = std::max(r1, r);
        c0_ = std::min(c0_, c), c1 = std::max(c1, c);
    }
    rows_ = r1 - r0_ + 1, cols_ = c1 - c0_ + 1;
    slot_.assign(static_cast<std::size_t>(rows_) * cols_, -1);
    entries_.reserve(heights.size());
    for (const auto& [i, h] : heights) {
        int& k = slot_[static_cast<std::size_t>(i / scene_cols_ - r0_) * cols_ +
                       (i % scene_cols_ - c0_)];
        if (k < 0) {
            k = static_cast<int>(entries_.size());
            entries_.emplace_back(i, h);
        } else if (h > entries_[k].second) {
            entries_[k].second = h;
        }
        highest_ = std::max(highest_, h);
    }
}

FootprintTop templateTop(const RangeMap& scene, const GridProjection& proj,
                         const std::vector<Eigen::Vector3f>& template_points,
                         const Eigen::Isometry3d& T_world_part) {
    const double up = proj.towardSensor();
    thread_local std::vector<FootprintTop::Entry> heights;
    heights.clear();
    for (const Eigen::Vector3f& q : template_points) {
        const Eigen::Vector3d p = T_world_part * q.cast<double>();
        int row, col;
        if (!proj.cell(p, &row, &col)) continue;
        if (row < 0 || col < 0 || row >= scene.rows() || col >= scene.cols()) continue;
        heights.emplace_back(scene.index(row, col), up * p.z());
    }
    return FootprintTop(scene.cols(), heights);
}

FootprintTop outlineTop(const RangeMap& scene, const GridProjection& proj,
                        const PartOutline& outline, const Eigen::Isometry3d& T_world_part,
                        FootprintTop* top_only, bool spread_edge) {
    if (outline.empty()) return {};
    FootprintTop top = templateTop(scene, proj, *outline.top, T_world_part);
    if (!outline.body || outline.body->empty() || top.empty()) return top;
    // Template frame z is up in the rest the top was taken in.
    const double sin_tilt = (T_world_part.linear().col(2)).cross(Eigen::Vector3d::UnitZ()).norm();
    const double cell_mm = std::min(proj.dx_mm, proj.dy_mm);
    if (!proj.pinhole && outline.depth_mm * sin_tilt < 0.5 * cell_mm) return top;
    const FootprintTop body = templateTop(scene, proj, *outline.body, T_world_part);
    constexpr double kNone = -std::numeric_limits<double>::infinity();
    auto higher = [](double a, double b) { return std::max(a, b); };
    auto within = [](const ExtremeGrid& g, CellIndex i, const RangeMap& s) {
        const int r = s.rowOf(i), c = s.colOf(i);
        return g.contains(r, c) && g.at(r, c) != kNone;
    };
    std::vector<FootprintTop::Entry> far;
    {
        const ExtremeGrid near_top = extremeWithin(scene, top, 2, kNone, higher);
        for (const auto& entry : body)
            if (!within(near_top, entry.first, scene)) far.push_back(entry);
    }
    if (far.empty()) return top;
    if (top_only) *top_only = top;
    // The far samples and those joining them to the top; the body is
    // sampled two cells apart, so the gaps between them are closed: each
    // spread over its 3 x 3 cells (never over the top's), then, unless
    // spread_edge, a spread cell kept only if all its 8 neighbours are the
    // body's or the top's, which fills the gaps and adds nothing past the
    // outermost samples.
    const ExtremeGrid near_far =
        extremeWithin(scene, FootprintTop(scene.cols(), far), 2, kNone, higher);
    std::vector<FootprintTop::Entry> samples, spread;
    for (const auto& [i, h] : body) {
        if (top.count(i) || !within(near_far, i, scene)) continue;
        samples.emplace_back(i, h);
        spread.emplace_back(i, h);
        forEachNeighbour8(i, scene.rows(), scene.cols(), [&](CellIndex n) {
            if (!top.count(n)) spread.emplace_back(n, h);
        });
    }
    const FootprintTop sampled(scene.cols(), samples), dilated(scene.cols(), spread);
    std::vector<FootprintTop::Entry> heights(top.begin(), top.end());
    auto closed = [&](CellIndex i) {
        int around = 0;
        forEachNeighbour8(i, scene.rows(), scene.cols(),
                          [&](CellIndex n) { around += dilated.count(n) || top.count(n) ? 1 : 0; });
        return around == 8;
    };
    for (const auto& [i, h] : dilated)
        if (spread_edge || sampled.count(i) || closed(i)) heights.emplace_back(i, h);
    return FootprintTop(scene.cols(), heights);
}

double explainedPercent(const RangeMap& scene, const FootprintTop& top, double up,
                        const CellIndices& cells, double margin_mm,
                        const FootprintTop* silhouette_top) {
    if (cells.empty()) return 0.0;
    std::size_t explained = 0;
    for (CellIndex i : cells)
        if (explainedAt(scene, top, up, i, margin_mm) ||
            (silhouette_top && explainedAt(scene, *silhouette_top, up, i, margin_mm)))
            ++explained;
    return 100.0 * static_cast<double>(explained) / static_cast<double>(cells.size());
}

CoverCheck checkCover(const RangeMap& scene, const ClusterView& cluster,
                      const std::vector<Eigen::Vector3f>& template_points,
                      const Eigen::Isometry3d& T_world_part, double margin_mm,
                      const PartOutline& silhouette) {
    CoverCheck out;
    const double up = cluster.projection.towardSensor();
    const FootprintTop top = templateTop(scene, cluster.projection, template_points, T_world_part);
    FootprintTop silhouette_top;  // the top's cells, without the body
    const FootprintTop outline = silhouette.empty()
                                     ? FootprintTop{}
                                     : outlineTop(scene, cluster.projection, silhouette,
                                                  T_world_part, &silhouette_top, true);
    std::optional<TopNearby> outline_nearby, top_nearby;
    // Something else's surface above the part's top at a cell: cover.
    auto coveredAt = [&](CellIndex i, double h) {
        const Point3f& s = scene[i];
        if (!s.valid() || !(up * s.z > h + margin_mm)) return false;
        // Only a cluster cell above the part needs the (dense) nearby tops.
        const int w = cluster.windowIndex(scene.rowOf(i), scene.colOf(i));
        if (w >= 0 && cluster.valid(w)) {
            if (!outline.empty()) {
                if (!outline_nearby) outline_nearby.emplace(scene, outline);
                if (partItself(scene, cluster, *outline_nearby, up, i, margin_mm)) return false;
            }
            if (!top_nearby) top_nearby.emplace(scene, top);
            if (partItself(scene, cluster, *top_nearby, up, i, margin_mm)) return false;
        }
        return onSurface(scene, scene.rowOf(i), scene.colOf(i));
    };
    out.footprint_cells = static_cast<int>(top.size());
    for (const auto& [i, h] : top) {
        const Point3f& s = scene[i];
        if (!s.valid()) {
            if (!selfShadowed(scene, cluster, outline, i)) ++out.unseen_cells;
            continue;
        }
        if (up * s.z < h - margin_mm && onSurface(scene, scene.rowOf(i), scene.colOf(i)))
            ++out.seen_through_cells;
        if (silhouette.empty() && coveredAt(i, h)) ++out.covered_cells;
    }
    if (silhouette.empty()) return out;
    // The silhouette's own cells, counted in the same pass unless the body
    // added some.
    auto countSilhouette = [&](CellIndex i) {
        ++out.silhouette_cells;
        if (!scene[i].valid() && !selfShadowed(scene, cluster, outline, i))
            ++out.silhouette_unseen_cells;
    };
    const bool body_added = !silhouette_top.empty();
    for (const auto& [i, h] : outline) {
        if (!innerCell(scene, outline, i)) continue;
        if (coveredAt(i, h)) ++out.covered_cells;
        if (!body_added) countSilhouette(i);
    }
    for (const auto& [i, h] : silhouette_top)
        if (innerCell(scene, silhouette_top, i)) countSilhouette(i);
    return out;
}

int modelOverCells(const FootprintTop& part, const FootprintTop& other, double margin_mm) {
    int over = 0;
    for (const auto& [i, h] : part) {
        const auto o = other.find(i);
        if (o != other.end() && o->second > h + margin_mm) ++over;
    }
    return over;
}

namespace {

// Cells of `part` that `keep` accepts where `other` lies more than margin_mm
// higher within reach_cells (Chebyshev) of the cell.
template <class Keep>
int nearOverCells(const RangeMap& scene, const FootprintTop& part, const FootprintTop& other,
                  int reach_cells, double margin_mm, Keep keep) {
    if (other.empty()) return 0;
    constexpr double kNone = -std::numeric_limits<double>::infinity();
    const ExtremeGrid near = extremeWithin(scene, other, reach_cells, kNone,
                                           [](double a, double b) { return std::max(a, b); });
    int over = 0;
    for (const auto& [i, h] : part) {
        const int row = scene.rowOf(i), col = scene.colOf(i);
        if (keep(i) && near.contains(row, col) && near.at(row, col) > h + margin_mm) ++over;
    }
    return over;
}

}  // namespace

int modelNearOverUnseenCells(const RangeMap& scene, const FootprintTop& part,
                             const FootprintTop& other, int reach_cells, double margin_mm) {
    return nearOverCells(scene, part, other, reach_cells, margin_mm,
                         [&](CellIndex i) { return !scene[i].valid(); });
}

int modelNearOverCells(const RangeMap& scene, const FootprintTop& part, const FootprintTop& other,
                       int reach_cells, double margin_mm) {
    return nearOverCells(scene, part, other, reach_cells, margin_mm,
                         [](CellIndex) { return true; });
}

int crowdingCells(const RangeMap& scene, const ClusterView& cluster,
                  const std::vector<Eigen::Vector3f>& outline_points,
                  const Eigen::Isometry3d& T_world_part, int clearance_cells, double margin_mm,
                  std::vector<CellIndex>* cells) {
    const double up = cluster.projection.towardSensor();
    const FootprintTop outline =
        templateTop(scene, cluster.projection, outline_points, T_world_part);
    if (outline.empty()) return 0;
    const TopNearby nearby(scene, outline);
    // Per cell near the outline, its lowest height within clearance_cells:
    // a surface above it there is higher than the part where they meet.
    constexpr double kNone = std::numeric_limits<double>::infinity();
    const ExtremeGrid lowest = extremeWithin(scene, outline, clearance_cells, kNone,
                                             [](double a, double b) { return std::min(a, b); });
    int crowded = 0;
    for (int row = lowest.box.row_min; row <= lowest.box.row_max; ++row) {
        for (int col = lowest.box.col_min; col <= lowest.box.col_max; ++col) {
            const double h = lowest.at(row, col);
            const Point3f& s = scene.at(row, col);
            if (h == kNone || !s.valid() || !(up * s.z > h + margin_mm)) continue;
            const CellIndex i = scene.index(row, col);
            if (partItself(scene, cluster, nearby, up, i, margin_mm) || !onSurface(scene, row, col))
                continue;
            ++crowded;
            if (cells) cells->push_back(i);
        }
    }
    return crowded;
}

int darkContactCells(const RangeMap& scene, const ClusterView& cluster,
                     const std::vector<Eigen::Vector3f>& outline_points,
                     const Eigen::Isometry3d& T_world_part, int reach_cells, double margin_mm,
                     const std::vector<uint8_t>* identified) {
    const double up = cluster.projection.towardSensor();
    const FootprintTop outline =
        templateTop(scene, cluster.projection, outline_points, T_world_part);
    const TopNearby nearby(scene, outline);
    const int cols = scene.cols();
    const CellBox window = extent(scene, outline, reach_cells, false);
    auto inWindow = [&](int r, int c) {
        return r >= window.row_min && r <= window.row_max && c >= window.col_min &&
               c <= window.col_max;
    };
    // Flood each dark region from the part's unseen inner cells; the region's
    // reference height is the lowest top of the part where it enters it.
    std::unordered_map<CellIndex, int> region;  // dark cell -> region
    std::vector<int> region_cells;              // unseen inner cells per region
    std::vector<CellIndex> stack;
    int dark_contact = 0;
    for (const auto& [seed, seed_h] : outline) {
        if (scene[seed].valid() || region.count(seed) || !innerCell(scene, outline, seed)) continue;
        const int id = static_cast<int>(region_cells.size());
        region_cells.push_back(0);
        double h_ref = seed_h;
        bool reaches = false;
        std::vector<double> foreign;  // heights of the surfaces bordering the region
        stack.assign(1, seed);
        region.emplace(seed, id);
        while (!stack.empty()) {
            const CellIndex i = stack.back();
            stack.pop_back();
            const auto in_outline = outline.find(i);
            if (in_outline != outline.end()) {
                h_ref = std::min(h_ref, in_outline->second);
                ++region_cells[id];
            }
            const int row = scene.rowOf(i), col = scene.colOf(i);
            for (int dr = -1; dr <= 1; ++dr) {
                for (int dc = -1; dc <= 1; ++dc) {
                    const int r = row + dr, c = col + dc;
                    if (r < 0 || c < 0 || r >= scene.rows() || c >= cols) continue;
                    if (!inWindow(r, c)) {
                        // Leaves the window: unknown, assume the worst; against
                        // unidentified surfaces only, a surface it may reach
                        // there is no evidence of one.
                        reaches = reaches || !identified;
                        continue;
                    }
                    const CellIndex n = scene.index(r, c);
                    const Point3f& p = scene[n];
                    if (!p.valid()) {
                        if (region.emplace(n, id).second) stack.push_back(n);
                        continue;
                    }
                    if (partItself(scene, cluster, nearby, up, n, margin_mm)) continue;
                    if (!onSurface(scene, r, c)) continue;  // an outlier is no surface
                    if (identified && (*identified)[static_cast<std::size_t>(n)]) continue;
                    foreign.push_back(up * p.z);
                }
            }
        }
        for (double z : foreign) reaches = reaches || z > h_ref + margin_mm;
        if (reaches) dark_contact += region_cells[id];
    }
    return dark_contact;
}

int continuedCells(const RangeMap& scene, const ClusterView& cluster,
                   const std::vector<Eigen::Vector3f>& outline_points,
                   const Eigen::Isometry3d& T_world_part, double margin_mm, int* ring_cells) {
    const double up = cluster.projection.towardSensor();
    const FootprintTop outline =
        templateTop(scene, cluster.projection, outline_points, T_world_part);
    if (outline.empty()) return 0;
    // The ring 2-3 cells out: beyond the footprint's sampling holes (a hole
    // has footprint cells next to it), close enough that the part's edge top
    // is the reference.
    constexpr double kNone = -std::numeric_limits<double>::infinity();
    auto higher = [](double a, double b) { return std::max(a, b); };
    const ExtremeGrid near1 = extremeWithin(scene, outline, 1, kNone, higher);
    const ExtremeGrid near3 = extremeWithin(scene, outline, 3, kNone, higher);
    int continued = 0, ring = 0;
    for (int row = near3.box.row_min; row <= near3.box.row_max; ++row) {
        for (int col = near3.box.col_min; col <= near3.box.col_max; ++col) {
            const double edge = near3.at(row, col);
            if (edge == kNone || (near1.contains(row, col) && near1.at(row, col) != kNone))
                continue;
            ++ring;
            const int w = cluster.windowIndex(row, col);
            if (w < 0 || !cluster.valid(w)) continue;
            if (std::abs(up * scene.at(row, col).z - edge) <= margin_mm) ++continued;
        }
    }
    if (ring_cells) *ring_cells = ring;
    return continued;
}

}  // namespace pickcell
