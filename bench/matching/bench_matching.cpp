// Matching benchmark (bench/matching/README.md has the measured table).
//  1. One fine alignment, template ~5 000 points, cluster ~20 000 cells, from a
//     3° / 1.5° / 1 mm perturbed start: pickcell's grid ICP (Ceres) against
//     pcl::IterativeClosestPointWithNormals (kd-tree build included) with the
//     same normals, same start, same run; accuracy of both against the truth.
//  2. The paper's workload end to end: 13 clusters x 8 templates, coarse (no
//     initial guess) + fine + disparity + ranking, on 1 and 2 threads.
#include <pcl/registration/icp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "matching/align.h"
#include "matching/match.h"
#include "part_scenes.h"

using namespace pickcell;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a) {
    return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
}
// Process CPU time, ms: on a shared machine wall time also counts other
// processes' turns; CPU time counts only this work (summed over threads).
double cpuMs() { return 1000.0 * std::clock() / CLOCKS_PER_SEC; }
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
void error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth, double& mm, double& deg) {
    mm = (est.translation() - truth.translation()).norm();
    deg = Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle() * 180 / M_PI;
}

test::Part scaled(test::Part p, double s, const std::string& name) {
    auto h = p.height;
    p.height = [h, s](double x, double y) { return s * h(x / s, y / s); };
    p.radius *= s;
    p.name = name;
    return p;
}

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

void oneAlignment(int repeats) {
    const test::Sensor sensor;
    const test::Part part = scaled(test::wedge(), 1.2, "wedge_l");  // ~20 000 cells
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
            const double c0 = cpuMs();
            s = alignIcp(t.fine, cluster, init, o);
            times.push_back(ms(a));
            cpu.push_back(cpuMs() - c0);
        }
        double mm, deg;
        error(toWorldPart(s.pose, t.centroid), truth, mm, deg);
        std::printf(
            "| pickcell grid ICP (Ceres, analytic, 1 block), boundary share %.2f | %zu | %.2f | "
            "%.2f "
            "| %d | %.4f | %.4f |\n",
            boundary, t.fine.size(), median(times), median(cpu), s.iterations, mm, deg);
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
        const double c0 = cpuMs();
        pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
        icp.setInputSource(source);
        icp.setInputTarget(target);
        icp.setMaxCorrespondenceDistance(2.0);
        icp.setMaximumIterations(50);
        icp.setTransformationEpsilon(1e-12);
        icp.setEuclideanFitnessEpsilon(1e-12);
        pcl::PointCloud<pcl::PointNormal> aligned;
        icp.align(aligned, start.matrix().cast<float>());
        times.push_back(ms(a));
        cpu.push_back(cpuMs() - c0);
        result = icp.getFinalTransformation();
        iterations = icp.hasConverged() ? 1 : 0;
    }
    Eigen::Isometry3d T(result.cast<double>());
    double mm, deg;
    error(T, truth, mm, deg);
    std::printf(
        "| pcl::IterativeClosestPointWithNormals (kd-tree build included) | %zu | %.2f | %.2f | %s "
        "| %.4f | %.4f |\n",
        source->size(), median(times), median(cpu), iterations ? "conv." : "not conv.", mm, deg);
}

void paperWorkload(int repeats) {
    const test::Sensor sensor;
    std::vector<test::Part> parts = {test::box(30, 18, 10),
                                     test::cylinder(10, 12),
                                     test::lShape(),
                                     test::wedge(),
                                     test::pyramid(),
                                     scaled(test::box(30, 18, 10), 0.8, "box_s"),
                                     scaled(test::cylinder(10, 12), 0.75, "cylinder_s"),
                                     scaled(test::wedge(), 0.8, "wedge_s")};
    std::vector<Template> templates;
    for (std::size_t k = 0; k < parts.size(); ++k) {
        templates.push_back(test::makeTemplate(parts[k], static_cast<int>(k), sensor, 50 + k));
    }
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> yaw(0, 2 * M_PI);
    std::vector<test::Placed> placed;
    for (int s = 0; s < 13; ++s) {
        placed.push_back({s % 8, test::pose(yaw(rng), 21.5 + 43 * (s % 4), 21.5 + 43 * (s / 4))});
    }
    const test::Scene scene = test::render(parts, placed, 860, 1147, 0.0, 0.0, sensor, 9);
    std::printf(
        "\n2. paper workload: 13 clusters x 8 templates = 104 alignments, no initial guess\n");
    std::printf(
        "| threads | median wall ms | median CPU ms | CPU ms per alignment | correct | median err "
        "mm | median err deg |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (int threads : {1, 2}) {
        MatchingParams params;
        params.threads = threads;
        std::vector<double> times, cpu;
        MatchResult r;
        for (int k = 0; k < repeats; ++k) {
            const auto a = Clock::now();
            const double c0 = cpuMs();
            r = matchClusters(scene.map, scene.clusters, templates, params);
            times.push_back(ms(a));
            cpu.push_back(cpuMs() - c0);
        }
        int correct = 0;
        std::vector<double> mm, deg;
        for (std::size_t c = 0; c < placed.size(); ++c) {
            const ClusterMatch& m = r.clusters[c];
            if (!m.assigned || templates[m.pick.template_index].part != parts[placed[c].part].name)
                continue;
            ++correct;
            if (templates[m.pick.template_index].symmetry.kind != Symmetry::Kind::kNone) continue;
            double e_mm, e_deg;
            error(m.pick.T_world_part, placed[c].T_world_part, e_mm, e_deg);
            mm.push_back(e_mm), deg.push_back(e_deg);
        }
        std::printf("| %d | %.1f | %.1f | %.2f | %d / 13 | %.4f | %.4f |\n", threads, median(times),
                    median(cpu), median(cpu) / 104.0, correct, mm.empty() ? NAN : median(mm),
                    deg.empty() ? NAN : median(deg));
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
    oneAlignment(repeats);
    paperWorkload(std::max(1, repeats / 4));
    return 0;
}
