#pragma once
// Safety gate: is anything lying over the part as the matcher placed it?
//
// Segmentation decides occlusion between clusters from their bounding boxes
// (method.md §3); a part covered at one tip by a neighbour can pass that test
// when the boxes miss each other or the overlap holds only one cluster's points.
// Once the template is aligned, the question can be asked cell by cell: the
// aligned template predicts the part's top surface in every cell of its
// footprint; a scene cell there that lies more than a margin nearer the sensor
// than the prediction is something on top of the part (if it is a surface,
// not a speck: 3 or more neighbours at its height), even if segmentation gave
// it to the part's cluster: a cell of the cluster is the part only where the
// aligned template reaches up to it (within the margin, 2 cells around).
// The same prediction is compared with what the sensor saw below it (a
// surface seen farther than the prediction: the part cannot be there) and
// with what it did not see at all (no data: something may hide there);
// matching/gates.h turns the counts into decisions.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/range_map.h"
#include "matching/cluster_view.h"

namespace pickcell {

struct CoverCheck {
    int footprint_cells = 0;  // scene cells the aligned template covers
    int covered_cells = 0;  // ... where another surface lies above it (of the silhouette, if known)
    int seen_through_cells = 0;  // ... where the sensor saw a surface below it
    int unseen_cells = 0;        // ... where the sensor saw nothing (not the part's own shadow)
    int silhouette_cells = 0;    // inner cells of the silhouette (0 if not known)
    int silhouette_unseen_cells = 0;  // ... where the sensor saw nothing (as above)

    double percentOfFootprint(int cells) const {
        return 100.0 * cells / std::max(1, footprint_cells);
    }
};

// A part's outline points in its template frame: its top surface (one point
// per cell of its rest: the model silhouette, or the scanned points) and, if
// known, the rest of its model surface (Template::body) with its depth
// (highest minus lowest z of top and body, mm).
struct PartOutline {
    PartOutline() = default;
    // Implicit: a bare top is an outline (the scanned points, a test's square).
    PartOutline(const std::vector<Eigen::Vector3f>& top_points,
                const std::vector<Eigen::Vector3f>* body_points = nullptr, double depth = 0.0)
        : top(&top_points), body(body_points), depth_mm(depth) {}
    bool empty() const { return !top || top->empty(); }

    const std::vector<Eigen::Vector3f>* top = nullptr;
    const std::vector<Eigen::Vector3f>* body = nullptr;
    double depth_mm = 0.0;
};

// One height per footprint cell (scene index), dense over the footprint's
// extent, so that a lookup is an array read: a hash map, a node per cell, was
// a tenth of matching's time in the paper workload. Iterates over
// (cell, height) in the order the cells were first met.
class FootprintTop {
  public:
    using Entry = std::pair<CellIndex, double>;
    using const_iterator = std::vector<Entry>::const_iterator;

    FootprintTop() = default;
    // The highest height of each cell in `heights`, cells of a map `scene_cols` wide.
    FootprintTop(int scene_cols, const std::vector<Entry>& heights);

    const_iterator begin() const { return entries_.begin(); }
    const_iterator end() const { return entries_.end(); }
    std::size_t size() const { return entries_.size(); }
    bool empty() const { return entries_.empty(); }
    const_iterator find(CellIndex i) const {
        if (i < 0) return end();
        const int r = i / scene_cols_ - r0_, c = i % scene_cols_ - c0_;
        if (r < 0 || c < 0 || r >= rows_ || c >= cols_) return end();
        const int k = slot_[static_cast<std::size_t>(r) * cols_ + c];
        return k < 0 ? end() : entries_.begin() + k;
    }
    std::size_t count(CellIndex i) const { return find(i) != end() ? 1 : 0; }
    // The highest height of any cell (-infinity if it has none).
    double highest() const { return highest_; }
    // The footprint's extent in scene cells (empty if it has no cell).
    CellBox box() const {
        if (empty()) return {};
        return {r0_, r0_ + rows_ - 1, c0_, c0_ + cols_ - 1};
    }

  private:
    int scene_cols_ = 1, r0_ = 0, c0_ = 0, rows_ = 0, cols_ = 0;
    double highest_ = -std::numeric_limits<double>::infinity();
    std::vector<int> slot_;  // per cell of the extent, its entry; -1 if none
    std::vector<Entry> entries_;
};

// Per footprint cell (scene index) of the aligned template, its surface nearest
// the sensor, as up * z (GridProjection::towardSensor): what a vertical ray
// would meet first if the part were alone.
FootprintTop templateTop(const RangeMap& scene, const GridProjection& projection,
                         const std::vector<Eigen::Vector3f>& template_points,
                         const Eigen::Isometry3d& T_world_part);

// The aligned outline's top per cell: templateTop of its top points, and
// where its posed body reaches 3 or more cells past them (a part tipped off
// the rest its top was taken in: a box leaning 41° on a blob shows from above
// a lower body its top surface never covered), the body's top there and in
// the cells within 2 of those not the top's own. Within 2 cells of the top
// the body is left out: sampling and binning put it there at any pose, the
// top's heights hold. Skipped when depth * sin(tilt) is under half a cell:
// the result would be the top alone (a body point starts at most 1.5 cells
// from a top point, in its cell or, on a flank at the rim, a neighbour's, and
// moves at most that much relative to it, so it lands within 2). The body is
// sampled two cells apart: its gaps are closed, and its edge is the
// outermost samples' cells, or with spread_edge one cell past them (for the
// cover test, whose inner cells take that cell back and so look at every
// sampled cell). top_only, if given, gets templateTop of the top points if
// the body adds cells, else stays empty (the result is the top).
FootprintTop outlineTop(const RangeMap& scene, const GridProjection& projection,
                        const PartOutline& outline, const Eigen::Isometry3d& T_world_part,
                        FootprintTop* top_only = nullptr, bool spread_edge = false);

// Share (%) of `cells` that the aligned template explains: the cell, or one of
// its 4-neighbours (footprint sampling leaves holes), is in the footprint with
// the scene's z within margin_mm of the template's top there, or of the
// silhouette's top (templateTop of Template::silhouette, when given: the
// part's whole top surface, which the scan shows only where its own shadow
// and viewing angle let it; the scene shows the part from another yaw).
double explainedPercent(const RangeMap& scene, const FootprintTop& top, double up,
                        const CellIndices& cells, double margin_mm,
                        const FootprintTop* silhouette_top = nullptr);

// Whether the aligned outline (outlineTop) hides its own cell i from the
// sensor (cluster.shadows): a cell of it higher than the camera's ray from
// the cell (rising camera_rise mm per mm of y toward the camera) or than the
// laser's ray to it (from the cell to the fan's origin, across x). The scan
// of a part lying so has no data there whatever lies around it. False where
// the geometry is not modelled or i is no outline cell.
bool selfShadowed(const RangeMap& scene, const ClusterView& cluster, const FootprintTop& outline,
                  CellIndex i);

// template_points in the template frame; T_world_part places them in the scene.
// With the part's silhouette (Template::silhouette, same frame), cover is
// looked for over the silhouette, shrunk by one cell against pose and
// sampling error, instead of over the scanned points: a neighbour over a
// flank the scan never saw is cover too; and over the body it reaches out
// with when tipped (outlineTop, to the outermost body samples). The
// silhouette's unseen cells are those of its top only (a tipped part's
// lower body is mostly its own shadow). The other counts stay on the
// scanned points (the sensor cannot see a steep flank, so it is no evidence).
// Unseen cells, of the footprint and of the silhouette, are only those the
// outline does not hide from the sensor itself (selfShadowed).
CoverCheck checkCover(const RangeMap& scene, const ClusterView& cluster,
                      const std::vector<Eigen::Vector3f>& template_points,
                      const Eigen::Isometry3d& T_world_part, double margin_mm,
                      const PartOutline& silhouette = {});

// Cells of one aligned silhouette (templateTop of Template::silhouette)
// where another's top lies more than margin_mm higher: another identified
// part's model over this one, straight down, as the ground truth defines
// cover. The scan cannot show such an overhang where it falls at the part's
// outline (the cover test skips outline cells) or in a shadow; the other
// part's model can. Outline cells count too: a neighbour's rim over the
// part's is a sliver one or two cells wide (seed 52: 24 cells of the truth,
// 1 of them inner), and counting them lost no right pick over the 150
// evaluation scenes. The tops are compared cell by cell, so their
// projections must agree (matchClusters projects each model with its own
// view's fit of the scanner's grid).
int modelOverCells(const FootprintTop& part, const FootprintTop& other, double margin_mm);

// Cells of `part` the sensor saw nothing of where `other` lies more than
// margin_mm higher within reach_cells (Chebyshev) of the cell: the same
// overhang where a shadow hides it and the two posed outlines are a cell or
// so off (seed 5017: a blob's flank over a pin by 7 cells of the truth, in
// the blob's shadow; the two models share 1 cell).
int modelNearOverUnseenCells(const RangeMap& scene, const FootprintTop& part,
                             const FootprintTop& other, int reach_cells, double margin_mm);

// Cells of `part` where `other` lies more than margin_mm higher within
// reach_cells of the cell, seen or not: another part's model pressed against
// or over this one's outline, a cell or so off (crowding_check unidentified:
// a neighbour the scene shows crowding the part, once identified, must keep
// its model this far away).
int modelNearOverCells(const RangeMap& scene, const FootprintTop& part, const FootprintTop& other,
                       int reach_cells, double margin_mm);

// Scene cells, not the part itself (as above), within clearance_cells (Chebyshev) of
// the aligned outline (silhouette if known, else the scanned points) whose
// surface lies more than margin_mm above the outline's highest z at a cell
// that close: a neighbour over or pressed against the part's flank, which
// the cover test (inner silhouette cells only) cannot tell from a neighbour
// that merely lies beside it. With `cells`, the crowding cells are appended
// to it.
int crowdingCells(const RangeMap& scene, const ClusterView& cluster,
                  const std::vector<Eigen::Vector3f>& outline_points,
                  const Eigen::Isometry3d& T_world_part, int clearance_cells, double margin_mm,
                  std::vector<CellIndex>* cells = nullptr);

// Unseen cells of the aligned footprint (silhouette if known) in regions of
// no data that enter it at an inner cell and reach, within reach_cells of the footprint's box,
// a surface (not the part's own, not an outlier) higher than the part where the region
// enters it, or leaves that window: what the sensor did not see there may be
// that surface's overhang lying on the part (a cover hidden in its own or a
// neighbour's shadow). With `identified` (one flag per scene cell), a
// surface counts only where it is not flagged (a part no match identified),
// and leaving the window does not count.
int darkContactCells(const RangeMap& scene, const ClusterView& cluster,
                     const std::vector<Eigen::Vector3f>& outline_points,
                     const Eigen::Isometry3d& T_world_part, int reach_cells, double margin_mm,
                     const std::vector<uint8_t>* identified = nullptr);

// Cells of the cluster in the ring 2-3 cells outside the aligned outline's
// footprint (beyond its sampling holes, which have footprint cells next to
// them) at the height of the outline's highest top within 3 cells (within
// margin_mm): the surface goes on past the part's edge, so the cluster holds
// more than this part there (another part's face the template fits a piece
// of, or a neighbour touching it at the same height). ring_cells, if given,
// gets the ring's size.
int continuedCells(const RangeMap& scene, const ClusterView& cluster,
                   const std::vector<Eigen::Vector3f>& outline_points,
                   const Eigen::Isometry3d& T_world_part, double margin_mm,
                   int* ring_cells = nullptr);

}  // namespace pickcell
