// Full segmentation against PCL's StatisticalOutlierRemoval + EuclideanClusterExtraction
// on the same plate-free points, in the same run (conventions §11).
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <vector>

#include "core/cloud_io.h"
#include "segmentation/clustering.h"
#include "segmentation/segment.h"
#include "synthetic_scene.h"

namespace pickcell {
namespace {

double threadCpuMs() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// FNV-1a over everything segment() returns that later stages use (cells, boxes,
// selection, occlusions, filter statistics, counts): equal digests before and
// after an optimisation show the results are bit-identical on these scenes.
class Digest {
  public:
    template <class T>
    void add(const T& v) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        for (unsigned char c : b) h_ = (h_ ^ c) * 1099511628211ull;
    }
    template <class T>
    void addAll(const std::vector<T>& v) {
        add(v.size());
        for (const T& x : v) add(x);
    }
    uint64_t value() const { return h_; }

  private:
    uint64_t h_ = 1469598103934665603ull;
};

uint64_t digestOf(const SegmentationResult& r, const std::vector<float>& d_mean) {
    Digest d;
    d.addAll(d_mean);
    for (const SegmentedCluster& c : r.clusters) {
        d.addAll(c.cells);
        d.addAll(c.filtered_cells);
        d.add(c.box);
        d.add(c.mean_z_mm);
        d.add(c.selected);
        d.addAll(c.occluded_by);
        d.addAll(c.occludes);
    }
    for (const Occlusion& o : r.occlusions) {
        d.add(o.upper);
        d.add(o.lower);
        d.add(o.upper_mean_z);
        d.add(o.lower_mean_z);
    }
    const DistanceStats& s = r.filter_stats;
    d.add(s.mu);
    d.add(s.sigma);
    d.add(s.threshold);
    d.addAll(s.histogram);
    const SegmentationCounts& n = r.counts;
    for (int v :
         {n.valid_cells, n.plate_cells, n.object_cells, n.filtered_out, n.isolated, n.clusters,
          n.noise_clusters, n.noise_points, n.selected, n.occluded, n.regained, n.unclaimed}) {
        d.add(v);
    }
    return d.value();
}

// Median wall-clock ms of f over the runs; *cpu_ms gets the median thread CPU ms,
// which a machine shared with other jobs inflates less than wall time.
double medianMs(int runs, const std::function<void()>& f, double* cpu_ms) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < runs; ++i) {
        const double c0 = threadCpuMs();
        const auto t0 = std::chrono::steady_clock::now();
        f();
        wall.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        cpu.push_back(threadCpuMs() - c0);
    }
    *cpu_ms = median(cpu);
    return median(wall);
}

void run(const char* name, const bench::SceneSpec& spec, int runs, bool with_pcl) {
    RangeMap empty;
    const RangeMap scan = bench::syntheticScene(spec, &empty);
    SegmentationParams params;
    const PlateFit fit = fitPlate(empty, params.plate);
    if (!fit.ok) {
        std::printf("%s: plate fit failed: %s\n", name, fit.message.c_str());
        return;
    }
    // Ours: stage medians over the runs.
    std::vector<SegmentationResult> results;
    double total_cpu = 0, sor_cpu = 0, ece_cpu = 0;
    const double total = medianMs(
        runs, [&] { results.push_back(segment(scan, fit.model, params)); }, &total_cpu);
    auto stage = [&](double StageTimings::*field) {
        std::vector<double> v;
        for (const auto& r : results) v.push_back(r.ms.*field);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    const SegmentationResult& res = results.front();
    const PlateSubtraction objects = subtractPlate(scan, fit.model, params.plate);
    const NeighbourDistances nd = meanNeighbourDistances(
        scan, objects.object_cells, params.filter.neighbours, params.filter.max_search_mm);
    std::printf("\n%s: %d x %d map, %d valid, %d object points, %d parts\n", name, scan.rows(),
                scan.cols(), res.counts.valid_cells, res.counts.object_cells, spec.parts);
    std::printf("  result digest %016llx (k-NN candidates %lld)\n",
                static_cast<unsigned long long>(digestOf(res, nd.d_mean)), nd.candidates);
    if (!with_pcl) {
        std::printf(
            "  ours: total %.2f ms (CPU %.2f), filter %.2f, clustering %.2f, "
            "restoration %.2f, plate %.2f, selection %.2f\n",
            total, total_cpu, stage(&StageTimings::filter), stage(&StageTimings::clustering),
            stage(&StageTimings::restoration), stage(&StageTimings::plate),
            stage(&StageTimings::selection));
        return;
    }

    // PCL on the same object points (unorganised: the organised path aborts on NaN
    // cells in Debian's asserting build unless given indices, pitfalls.md).
    const auto cloud = toPcl(scan, objects.object_cells).makeShared();
    pcl::PointCloud<pcl::PointXYZ>::Ptr filtered(new pcl::PointCloud<pcl::PointXYZ>);
    const int pcl_runs = std::max(1, runs / 3);
    const double pcl_sor = medianMs(
        pcl_runs,
        [&] {
            pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
            sor.setInputCloud(cloud);
            sor.setMeanK(params.filter.neighbours);
            sor.setStddevMulThresh(params.filter.alpha);
            sor.filter(*filtered);
        },
        &sor_cpu);
    std::vector<pcl::PointIndices> pcl_clusters;
    const double pcl_ece = medianMs(
        pcl_runs,
        [&] {
            pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
                new pcl::search::KdTree<pcl::PointXYZ>(false));
            tree->setInputCloud(filtered);
            pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
            ece.setClusterTolerance(params.clustering.distance_mm);
            ece.setMinClusterSize(params.clustering.min_points);
            ece.setSearchMethod(tree);
            ece.setInputCloud(filtered);
            pcl_clusters.clear();
            ece.extract(pcl_clusters);
        },
        &ece_cpu);

    std::printf("  ours: %d filtered out, %d clusters (%d selected); PCL: %zu kept, %zu clusters\n",
                res.counts.filtered_out, res.counts.clusters, res.counts.selected, filtered->size(),
                pcl_clusters.size());
    std::printf("| stage | pickcell ms | PCL ms | PCL / pickcell |\n|---|---|---|---|\n");
    std::printf("| plate subtraction | %.2f | - | - |\n", stage(&StageTimings::plate));
    std::printf("| statistical filter (k=%d) | %.2f | %.1f | %.1fx |\n", params.filter.neighbours,
                stage(&StageTimings::filter), pcl_sor, pcl_sor / stage(&StageTimings::filter));
    std::printf("| Euclidean clustering (%.1f mm) | %.2f | %.1f | %.1fx |\n",
                params.clustering.distance_mm, stage(&StageTimings::clustering), pcl_ece,
                pcl_ece / stage(&StageTimings::clustering));
    std::printf("| restoration | %.2f | - | - |\n", stage(&StageTimings::restoration));
    std::printf("| selection | %.2f | - | - |\n", stage(&StageTimings::selection));
    std::printf("| **total** | **%.2f** | **%.1f** | **%.1fx** |\n", total, pcl_sor + pcl_ece,
                (pcl_sor + pcl_ece) / total);
    std::printf("| total, thread CPU time | %.2f | %.1f | %.1fx |\n", total_cpu, sor_cpu + ece_cpu,
                (sor_cpu + ece_cpu) / total_cpu);
}

}  // namespace
}  // namespace pickcell

// segmentation_bench [runs] [--no-pcl] [--paper-only]: --no-pcl times pickcell only
// (profiling, before/after digests); --paper-only skips the 2560 x 2000 map.
int main(int argc, char** argv) {
    int runs = 9;
    bool with_pcl = true, large_map = true;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--no-pcl") == 0) {
            with_pcl = false;
        } else if (std::strcmp(argv[i], "--paper-only") == 0) {
            large_map = false;
        } else {
            runs = std::max(1, std::atoi(argv[i]));
        }
    }
    pickcell::bench::SceneSpec paper;
    pickcell::run("paper size", paper, runs, with_pcl);
    if (!large_map) return 0;
    pickcell::bench::SceneSpec large;
    large.rows = 2000;
    large.cols = 2560;
    large.parts = 16 * 6;  // same density over a 5.8x larger field
    large.seed = 2;
    pickcell::run("large", large, std::max(1, runs / 3), with_pcl);
    return 0;
}
