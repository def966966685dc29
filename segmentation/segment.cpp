#include "segmentation/segment.h"

#include <chrono>

#include "core/params.h"
#include "segmentation/clustering.h"
#include "segmentation/convexity.h"
#include "segmentation/restoration.h"

namespace pickcell {
namespace {

class Stopwatch {
  public:
    double lap() {  // ms since the last lap
        const auto now = std::chrono::steady_clock::now();
        const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
        last_ = now;
        return ms;
    }

  private:
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

template <class P>
bool sectionValid(const char* name, const P& p, std::string* error) {
    std::string e;
    if (isValid(p, &e)) return true;
    if (error) *error = std::string(name) + ": " + e;
    return false;
}

}  // namespace

bool isValid(const SegmentationParams& p, std::string* error) {
    return sectionValid("plate", p.plate, error) && sectionValid("filter", p.filter, error) &&
           sectionValid("clustering", p.clustering, error) &&
           sectionValid("selection", p.selection, error) &&
           sectionValid("restoration", p.restoration, error) &&
           sectionValid("convexity", p.convexity, error);
}

SegmentationResult segment(const RangeMap& scan, const PlateModel& plate,
                           const SegmentationParams& params) {
    SegmentationResult out;
    std::string error;
    if (!isValid(params, &error)) {
        out.message = "invalid segmentation params: " + error;
        return out;
    }
    Stopwatch total, watch;
    const PlateSubtraction objects = subtractPlate(scan, plate, params.plate);
    out.ms.plate = watch.lap();
    out.counts.plate_cells = objects.plate_cells;
    out.counts.object_cells = static_cast<int>(objects.object_cells.size());
    out.counts.valid_cells = out.counts.plate_cells + out.counts.object_cells;
    if (objects.object_cells.empty()) {
        out.ok = true;
        out.message = "no object cells above the plate";
        out.ms.total = total.lap();
        return out;
    }

    const FilterResult filtered = statisticalFilter(scan, objects.object_cells, params.filter);
    out.ms.filter = watch.lap();
    out.filter_stats = filtered.stats;
    out.counts.filtered_out = filtered.removed;
    out.counts.isolated = filtered.isolated;
    if (!filtered.ok) {
        out.message = filtered.message;
        return out;
    }

    Clustering clustering = euclideanClusters(scan, filtered.kept, params.clustering);
    out.ms.clustering = watch.lap();
    if (params.convexity.enabled) {
        ConvexSplit split =
            splitByConvexity(scan, clustering.clusters, params.clustering, params.convexity);
        clustering.clusters = std::move(split.clusters);
        clustering.noise_points += split.dropped_points;
        out.counts.convexity_cuts = split.cut_edges;
    }
    out.ms.convexity = watch.lap();
    out.counts.clusters = static_cast<int>(clustering.clusters.size());
    out.counts.noise_clusters = clustering.noise_clusters;
    out.counts.noise_points = clustering.noise_points;

    // Restoration before selection (the paper restores last): every cluster owns
    // cells during restoration whether selected or not, so the order does not
    // change what is restored, and selection then also sees the cells the filter
    // eroded next to the covering part, which are the evidence of the occlusion.
    Restoration restored = restoreClusters(scan, objects.object_cells, clustering.clusters,
                                           params.clustering, params.restoration);
    out.ms.restoration = watch.lap();
    out.counts.regained = restored.regained;
    out.counts.unclaimed = restored.unclaimed;
    if (params.restoration.enabled && params.restoration.cluster_unclaimed) {
        // Surfaces the filter removed whole join as clusters of their own,
        // after the others: the filtered and the restored cells are the same.
        for (CellIndices& c :
             unclaimedClusters(scan, objects.object_cells, restored.clusters, params.clustering)) {
            out.counts.unclaimed -= static_cast<int>(c.size());
            ++out.counts.unclaimed_clusters;
            clustering.clusters.push_back(c);
            restored.clusters.push_back(std::move(c));
        }
        out.counts.clusters = static_cast<int>(clustering.clusters.size());
        out.ms.restoration += watch.lap();
    }

    const Selection selection =
        selectClusters(scan, restored.clusters, params.selection, &objects.object_cells);
    out.ms.selection = watch.lap();

    const std::size_t n = clustering.clusters.size();
    out.clusters.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        SegmentedCluster& cl = out.clusters[k];
        cl.filtered_cells = std::move(clustering.clusters[k]);
        cl.cells = std::move(restored.clusters[k]);
        cl.box = boundingBox(scan, cl.cells);
        cl.mean_z_mm = meanZ(scan, cl.cells);
        cl.selected = selection.selected[k] != 0;
        cl.occluded_by = selection.occluded_by[k];
        out.counts.selected += cl.selected;
    }
    for (const Occlusion& o : selection.occlusions)
        out.clusters[o.upper].occludes.push_back(o.lower);
    for (std::size_t k = 0; k < n; ++k) {
        const std::vector<int>& by = out.clusters[k].occluded_by;
        if (by.size() == 1)
            out.clusters[static_cast<std::size_t>(by[0])].fragments.push_back(static_cast<int>(k));
    }
    out.occlusions = selection.occlusions;
    out.counts.occluded = out.counts.clusters - out.counts.selected;
    out.ms.total = total.lap();
    out.ok = true;
    out.message = std::to_string(out.counts.selected) + " of " +
                  std::to_string(out.counts.clusters) + " clusters selected";
    return out;
}

}  // namespace pickcell
