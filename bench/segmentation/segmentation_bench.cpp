// Full segmentation against PCL's StatisticalOutlierRemoval + EuclideanClusterExtraction
// on the same plate-free points, in the same run (conventions §11).
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <vector>

#include "common/bench_json.h"
#include "common/bench_timing.h"
#include "core/cloud_io.h"
#include "segmentation/clustering.h"
#include "segmentation/segment.h"
#include "segmentation/statistical_filter.h"
#include "synthetic_scene.h"

namespace pickcell {
namespace {

double threadCpuMs() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

using bench::median;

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

void run(const char* name, const bench::SceneSpec& spec, int runs, bench::JsonReport& report) {
    RangeMap empty;
    const RangeMap scan = bench::syntheticScene(spec, &empty);
    SegmentationParams params;
    params.filter.threads = 1;  // one core, as the target and PCL's chain
    const PlateFit fit = fitPlate(empty, params.plate);
    if (!fit.ok) {
        std::printf("%s: plate fit failed: %s\n", name, fit.message.c_str());
        return;
    }
    // Ours: stage medians over the runs. Each run's result replaces the last, as
    // in the pick cycle (keeping every result alive would hand each run fresh
    // pages, whose first-touch faults the cell does not pay in steady state).
    // One untimed run first: the stages' map-sized buffers are reused from
    // cycle to cycle (core/scratch.h), but the first run of a map size touches
    // them fresh, and on this VM a first-touch page fault costs about 8 us
    // (the large map's selection: 32 ms of its first run's 48 ms, 10 ms warm).
    // A single timed run of the large map (segmentation_bench 5) was that cold
    // run before.
    SegmentationResult res = segment(scan, fit.model, params);
    std::vector<StageTimings> timings;
    double total_cpu = 0, sor_cpu = 0, ece_cpu = 0;
    const double total = medianMs(
        runs,
        [&] {
            res = segment(scan, fit.model, params);
            timings.push_back(res.ms);
        },
        &total_cpu);
    auto stage = [&](double StageTimings::*field) {
        std::vector<double> v;
        for (const StageTimings& t : timings) v.push_back(t.*field);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };

    // PCL on the same object points (unorganised: the organised path aborts on NaN
    // cells in Debian's asserting build unless given indices, pitfalls.md).
    const PlateSubtraction objects = subtractPlate(scan, fit.model, params.plate);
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

    std::printf("\n%s: %d x %d map, %d valid, %d object points, %d parts\n", name, scan.rows(),
                scan.cols(), res.counts.valid_cells, res.counts.object_cells, spec.parts);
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
    // The paper: ~2 s for a filtered cloud of ~110 000 points (Core i5-3350P).
    std::printf(
        "| paper (fixed reference, %d object points here vs ~110 000) | %.0f | - | %.1fx |\n",
        res.counts.object_cells, 2000.0, 2000.0 / total);

    // The filter's k-NN search on the widest lanes this CPU has against the
    // SSE baseline (4 lanes) on the same object points: same d_mean, bit for bit.
    NeighbourDistances wide, sse;
    double wide_cpu = 0, sse_cpu = 0;
    const double wide_ms = medianMs(
        runs,
        [&] {
            wide = meanNeighbourDistances(scan, objects.object_cells, params.filter.neighbours,
                                          params.filter.max_search_mm, 1);
        },
        &wide_cpu);
    const double sse_ms = medianMs(
        runs,
        [&] {
            sse = meanNeighbourDistances(scan, objects.object_cells, params.filter.neighbours,
                                         params.filter.max_search_mm, 1, 4);
        },
        &sse_cpu);
    std::printf("  k-NN search: %d lanes %.2f ms, 4 lanes (SSE) %.2f ms (%.2fx), d_mean %s\n",
                wide.lanes, wide_ms, sse_ms, sse_ms / wide_ms,
                wide.d_mean == sse.d_mean ? "identical" : "DIFFERENT");

    const bench::json input = {{"rows", scan.rows()},
                               {"cols", scan.cols()},
                               {"object_points", res.counts.object_cells},
                               {"parts", spec.parts}};
    bench::json ours = bench::method("pickcell segment()", total, total_cpu,
                                     {{"clusters", res.counts.clusters},
                                      {"selected", res.counts.selected},
                                      {"true_parts", spec.parts}});
    ours["runs"] = runs;
    ours["knn_search"] = {{"lanes", wide.lanes},
                          {"median_ms", wide_ms},
                          {"sse_median_ms", sse_ms},
                          {"identical_to_sse", wide.d_mean == sse.d_mean}};
    bench::json peer = bench::method(
        "PCL StatisticalOutlierRemoval + EuclideanClusterExtraction", pcl_sor + pcl_ece,
        sor_cpu + ece_cpu, {{"clusters", pcl_clusters.size()}, {"true_parts", spec.parts}});
    peer["runs"] = pcl_runs;
    report.add(std::string("segmentation, ") + name, input, ours, {peer},
               bench::paperSegmentation());
}

// Time of segment() against the map size at the paper's density of parts: the
// grid algorithms are meant to be linear in the cells, so ms per Mpoint should
// stay flat (growth exponent log(t2/t1) / log(n2/n1) <= 1, on CPU time).
void scaling(int runs, bench::JsonReport& report) {
    std::printf("\nscaling: segment() against map size (paper aspect, 16 parts per 0.89 Mcells)\n");
    std::printf(
        "| Mcells | map | object points | parts | median wall ms | median CPU ms | ns per cell | "
        "growth exponent |\n|---|---|---|---|---|---|---|---|\n");
    double prev_ms = 0, prev_n = 0;
    bench::json rows = bench::json::array();
    for (const double mcells : {0.25, 0.5, 1.0, 2.0, 4.0}) {
        bench::SceneSpec spec;
        spec.cols = static_cast<int>(std::lround(std::sqrt(mcells * 1e6 * 720.0 / 1230.0)));
        spec.rows = static_cast<int>(std::lround(mcells * 1e6 / spec.cols));
        const double n = double(spec.rows) * spec.cols;
        spec.parts = std::max(1, static_cast<int>(std::lround(16.0 * n / (1230.0 * 720.0))));
        spec.seed = 10 + static_cast<uint32_t>(mcells * 4);
        RangeMap empty;
        const RangeMap scan = bench::syntheticScene(spec, &empty);
        SegmentationParams params;
        params.filter.threads = 1;
        const PlateFit fit = fitPlate(empty, params.plate);
        if (!fit.ok) continue;
        SegmentationResult res;
        double cpu = 0;
        const double wall = medianMs(
            mcells > 1.5 ? std::max(1, runs / 3) : runs,
            [&] { res = segment(scan, fit.model, params); }, &cpu);
        // On CPU time: other jobs on the shared machine inflate wall time unevenly.
        const double exponent = prev_n > 0 ? std::log(cpu / prev_ms) / std::log(n / prev_n) : NAN;
        char growth[16] = "-";
        if (prev_n > 0) std::snprintf(growth, sizeof growth, "%.2f", exponent);
        std::printf("| %.2f | %d x %d | %d | %d | %.1f | %.1f | %.1f | %s |\n", n / 1e6, spec.rows,
                    spec.cols, res.counts.object_cells, spec.parts, wall, cpu, 1e6 * wall / n,
                    growth);
        rows.push_back({{"cells", n},
                        {"object_points", res.counts.object_cells},
                        {"median_ms", wall},
                        {"cpu_ms", cpu},
                        {"ns_per_cell", 1e6 * wall / n},
                        {"growth_exponent", prev_n > 0 ? bench::json(exponent) : bench::json()}});
        prev_ms = cpu, prev_n = n;
    }
    bench::json ours =
        bench::method("pickcell segment()", rows.back()["median_ms"], rows.back()["cpu_ms"]);
    ours["scaling"] = rows;
    report.add("segmentation scaling, 0.25-4 Mcells", {{"cells", "0.25e6 .. 4e6"}}, ours);
}

}  // namespace
}  // namespace pickcell

int main(int argc, char** argv) {
    pickcell::bench::JsonReport report("segmentation_bench", argc, argv);
    const int runs = argc > 1 ? std::atoi(argv[1]) : 9;
    pickcell::bench::SceneSpec paper;
    pickcell::run("paper size", paper, runs, report);
    pickcell::bench::SceneSpec large;
    large.rows = 2000;
    large.cols = 2560;
    large.parts = 16 * 6;  // same density over a 5.8x larger field
    large.seed = 2;
    pickcell::run("large", large, std::max(1, runs / 3), report);
    pickcell::scaling(std::max(1, runs / 2), report);
    return 0;
}
