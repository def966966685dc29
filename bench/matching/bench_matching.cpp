// Matching benchmark (bench/matching/README.md has the measured table).
//  1. One fine alignment, template ~5 000 points, cluster ~20 000 cells, from a
//     3° / 1.5° / 1 mm perturbed start: pickcell's grid ICP (Ceres) against
//     pcl::IterativeClosestPointWithNormals (kd-tree build included) with the
//     same normals, same start, same run; accuracy of both against the truth.
//  2. The paper's workload end to end: 13 clusters x 8 templates, coarse (no
//     initial guess) + fine + disparity + ranking, on 1 and 2 threads.
//  3. Scaling: the same pipeline against clusters x templates, 1 x 1 ... 26 x 16.
#include <pcl/registration/icp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "common/bench_json.h"
#include "common/bench_timing.h"
#include "matching/align.h"
#include "matching/match.h"
#include "workload.h"

using namespace pickcell;
using bench::Clock;

namespace {

using bench::median;
using bench::msSince;
using bench::poseError;
using bench::processCpuMs;

pcl::PointCloud<pcl::PointNormal> withNormals(const ClusterView& v) {
    pcl::PointCloud<pcl::PointNormal> out;
    for (std::size_t i = 0; i < v.points.size(); ++i) {
        if (!v.valid(static_cast<int>(i)) || std::isnan(v.normals[i].x())) continue;
        pcl::PointNormal p;
        p.getVector3fMap() = v.points[i];
        p.getNormalVector3fMap() = v.normals[i];
        out.push_back(p);
    }
    return out;
}

void oneAlignment(int repeats, bench::JsonReport& report) {
    const test::Sensor sensor;
    const test::Part part = bench::scaled(test::wedge(), 1.2, "wedge_l");  // ~20 000 cells
    const Eigen::Isometry3d truth = test::pose(1.1, 30.0, 25.0);
    const test::Scene scene = test::render({part}, {{0, truth}}, 300, 400, 0.0, 0.0, sensor, 3);
    const Template tpl = test::makeTemplate(part, 1, sensor, 4);
    MatchingParams params;
    const ClusterView cluster = makeClusterView(scene.map, scene.clusters[0], params);

    Eigen::Isometry3d start = truth;  // 3° yaw, 1.5° roll, 1 mm off
    start.linear() = truth.linear() * Eigen::AngleAxisd(0.0524, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(0.0262, Eigen::Vector3d::UnitX());
    start.translation() += Eigen::Vector3d(0.6, -0.6, 0.5);

    std::printf(
        "\n1. one alignment: cluster %zu cells, template %zu points, start 3°/1.5°/1 mm off\n",
        cluster.count, templatePoints(tpl).size());
    std::printf(
        "| method | template points | median wall ms | median CPU ms | rounds | error mm | error "
        "deg |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    bench::json ours_default, ours_5000;  // 1 500 points (the default) and 5 000 (PCL's count)
    for (auto [n, boundary] : {std::pair{5000, 0.25}, {5000, 0.0}, {1500, 0.25}, {1000, 0.25}}) {
        params.fine_points = n;
        params.fine_boundary_fraction = boundary;
        const PreparedTemplate t = prepareTemplate(tpl, params);
        IcpOptions o;
        o.max_iterations = params.icp_max_iterations;
        const CentredPose init{Eigen::Quaterniond(start.linear()), start * t.centroid};
        std::vector<double> times, cpu;
        IcpSummary s;
        for (int k = 0; k < repeats; ++k) {
            const auto a = Clock::now();
            const double c0 = processCpuMs();
            s = alignIcp(t.fine, cluster, init, o);
            times.push_back(msSince(a));
            cpu.push_back(processCpuMs() - c0);
        }
        double mm, deg;
        poseError(toWorldPart(s.pose, t.centroid), truth, mm, deg);
        std::printf(
            "| pickcell grid ICP (Ceres, analytic, 1 block), boundary share %.2f | %zu | %.2f | "
            "%.2f "
            "| %d | %.4f | %.4f |\n",
            boundary, t.fine.size(), median(times), median(cpu), s.iterations, mm, deg);
        const bench::json m =
            bench::method("pickcell grid ICP, " + std::to_string(t.fine.size()) + " points",
                          median(times), median(cpu), {{"error_mm", mm}, {"error_deg", deg}});
        if (n == 1500) ours_default = m;
        if (n == 5000 && boundary > 0) ours_5000 = m;
    }
    // PCL: the same 5 000 template points and the same normals.
    params.fine_points = 5000;
    const PreparedTemplate t = prepareTemplate(tpl, params);
    const ClusterView tview = makeClusterView(tpl.map, validCells(tpl.map),
                                              params);  // template normals from its own grid
    pcl::PointCloud<pcl::PointNormal> all = withNormals(tview), src;
    for (std::size_t i = 0; i < all.size() && src.size() < 5000;
         i += std::max<std::size_t>(1, all.size() / 5000)) {
        src.push_back(all[i]);
    }
    const pcl::PointCloud<pcl::PointNormal>::Ptr target(
        new pcl::PointCloud<pcl::PointNormal>(withNormals(cluster)));
    const pcl::PointCloud<pcl::PointNormal>::Ptr source(new pcl::PointCloud<pcl::PointNormal>(src));
    std::vector<double> times, cpu;
    Eigen::Matrix4f result = Eigen::Matrix4f::Identity();
    int iterations = 0;
    for (int k = 0; k < std::max(3, repeats / 4); ++k) {
        const auto a = Clock::now();
        const double c0 = processCpuMs();
        pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
        icp.setInputSource(source);
        icp.setInputTarget(target);
        icp.setMaxCorrespondenceDistance(2.0);
        icp.setMaximumIterations(50);
        icp.setTransformationEpsilon(1e-12);
        icp.setEuclideanFitnessEpsilon(1e-12);
        pcl::PointCloud<pcl::PointNormal> aligned;
        icp.align(aligned, start.matrix().cast<float>());
        times.push_back(msSince(a));
        cpu.push_back(processCpuMs() - c0);
        result = icp.getFinalTransformation();
        iterations = icp.hasConverged() ? 1 : 0;
    }
    Eigen::Isometry3d T(result.cast<double>());
    double mm, deg;
    poseError(T, truth, mm, deg);
    std::printf(
        "| pcl::IterativeClosestPointWithNormals (kd-tree build included) | %zu | %.2f | %.2f | %s "
        "| %.4f | %.4f |\n",
        source->size(), median(times), median(cpu), iterations ? "conv." : "not conv.", mm, deg);
    const bench::json pcl = bench::method(
        "pcl::IterativeClosestPointWithNormals, " + std::to_string(source->size()) + " points",
        median(times), median(cpu), {{"error_mm", mm}, {"error_deg", deg}});
    const bench::json input = {{"cluster_cells", cluster.count},
                               {"start", "3 deg / 1.5 deg / 1 mm off"}};
    report.add("one fine alignment, default template points", input, ours_default, {pcl},
               bench::paperAlignment());
    report.add("one fine alignment, 5000 template points", input, ours_5000, {pcl},
               bench::paperAlignment());
}

struct Run {
    double wall = 0, cpu = 0;
    int correct = 0;
    std::vector<double> mm, deg;
};

// matchClusters over the workload, `repeats` times: medians and accuracy.
Run runWorkload(const bench::Workload& w, int threads, int repeats) {
    MatchingParams params;
    params.threads = threads;
    const bench::TimedMatch timed = bench::timedMatch(w, params, repeats);
    const MatchResult& r = timed.result;
    Run out;
    out.wall = median(timed.wall_ms), out.cpu = median(timed.cpu_ms);
    for (std::size_t c = 0; c < w.placed.size(); ++c) {
        const ClusterMatch& m = r.clusters[c];
        if (!m.assigned ||
            w.templates[m.pick.template_index].part != w.parts[w.placed[c].part].name)
            continue;
        ++out.correct;
        if (w.templates[m.pick.template_index].symmetry.kind != Symmetry::Kind::kNone) continue;
        double e_mm, e_deg;
        poseError(m.pick.T_world_part, w.placed[c].T_world_part, e_mm, e_deg);
        out.mm.push_back(e_mm), out.deg.push_back(e_deg);
    }
    return out;
}

void paperWorkload(int repeats, bench::JsonReport& report) {
    const bench::Workload w = bench::makeWorkload(13, 8);
    std::printf(
        "\n2. paper workload: 13 clusters x 8 templates = 104 alignments, no initial guess\n");
    std::printf(
        "| threads | median wall ms | median CPU ms | CPU ms per alignment | correct | median err "
        "mm | median err deg |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (int threads : {1, 2}) {
        const Run r = runWorkload(w, threads, repeats);
        std::printf("| %d | %.1f | %.1f | %.2f | %d / 13 | %.4f | %.4f |\n", threads, r.wall, r.cpu,
                    r.cpu / 104.0, r.correct, r.mm.empty() ? NAN : median(r.mm),
                    r.deg.empty() ? NAN : median(r.deg));
        bench::json m = bench::method(
            "pickcell matchClusters, " + std::to_string(threads) + " thread(s)", r.wall, r.cpu,
            {{"correct", r.correct},
             {"clusters", 13},
             {"median_error_mm", r.mm.empty() ? NAN : median(r.mm)},
             {"median_error_deg", r.deg.empty() ? NAN : median(r.deg)}});
        report.add("13 clusters x 8 templates, " + std::to_string(threads) + " thread(s)",
                   {{"clusters", 13}, {"templates", 8}, {"threads", threads}}, m, {},
                   bench::paperWorkload());
    }
    std::printf(
        "| paper (fixed reference, Core i5-3350P) | 7800 | - | 75 (70 per alignment) | - | - | - "
        "|\n");
}

// Time against clusters x templates on one thread: each pair is independent work,
// so ms per pair should stay flat (growth exponent <= 1 in the pair count).
void scaling(int repeats, bench::JsonReport& report) {
    std::printf("\n3. scaling: clusters x templates, 1 thread, clusters 50 mm apart\n");
    std::printf(
        "| clusters x templates | pairs | median wall ms | median CPU ms | CPU ms per pair | "
        "growth exponent | correct |\n|---|---|---|---|---|---|---|\n");
    bench::json rows = bench::json::array();
    double prev_cpu = 0, prev_pairs = 0;
    for (auto [c, t] : {std::pair{1, 1}, {4, 2}, {8, 4}, {13, 8}, {26, 8}, {13, 16}, {26, 16}}) {
        const bench::Workload w = bench::makeWorkload(c, t, 50.0);
        const Run r = runWorkload(w, 1, repeats);
        const double pairs = double(c) * t;
        const double exponent =
            prev_pairs > 0 ? std::log(r.cpu / prev_cpu) / std::log(pairs / prev_pairs) : NAN;
        char growth[16] = "-";
        if (prev_pairs > 0 && pairs != prev_pairs)
            std::snprintf(growth, sizeof growth, "%.2f", exponent);
        std::printf("| %d x %d | %.0f | %.1f | %.1f | %.2f | %s | %d / %d |\n", c, t, pairs, r.wall,
                    r.cpu, r.cpu / pairs, growth, r.correct, c);
        rows.push_back({{"clusters", c},
                        {"templates", t},
                        {"pairs", pairs},
                        {"median_ms", r.wall},
                        {"cpu_ms", r.cpu},
                        {"cpu_ms_per_pair", r.cpu / pairs},
                        {"correct", r.correct}});
        prev_cpu = r.cpu, prev_pairs = pairs;
    }
    bench::json m = bench::method("pickcell matchClusters, 1 thread", rows.back()["median_ms"],
                                  rows.back()["cpu_ms"]);
    m["scaling"] = rows;
    report.add("matching scaling, 1x1 .. 26x16", {{"pairs", "1 .. 416"}}, m);
}

}  // namespace

int main(int argc, char** argv) {
    bench::JsonReport report("bench_matching", argc, argv);
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
    oneAlignment(repeats, report);
    paperWorkload(std::max(1, repeats / 4), report);
    scaling(std::max(1, repeats / 7), report);
    return 0;
}
