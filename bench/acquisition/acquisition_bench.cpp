// Sustained acquisition from the simulated camera over GigE Vision on loopback:
// scans of 1280 x 2000 profiles, free-running, at several line rates. Reports achieved
// profiles/s, incomplete blocks, lost packets and the latency from the last block's
// arrival to the finished range map (ScanResult::map, converted block by block), and the
// CPU time the process spent per scan (camera server and client together). Before that, the
// conversion alone on one core: the old path (toRangeMap of the whole scan after the last
// block) against the new one (one block). Runs in its own loopback-only network namespace.
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "acquisition/profile_camera.h"
#include "calibration/sensor_to_world.h"
#include "common/bench_json.h"
#include "simcam/sim_camera_server.h"
#include "tests/acquisition/synthetic_scan.h"

namespace {

using Clock = std::chrono::steady_clock;

bool enterLoopbackOnlyNamespace() {
    if (unshare(CLONE_NEWNET) != 0) return false;
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    ifreq ifr{};
    std::snprintf(ifr.ifr_name, IFNAMSIZ, "lo");
    bool ok = fd >= 0 && ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
    ifr.ifr_flags |= IFF_UP | IFF_RUNNING;
    ok = ok && ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
    if (fd >= 0) close(fd);
    return ok;
}

double cpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Conversion alone, single-threaded: wall and CPU medians of `repeats` runs, ms.
template <class F>
std::pair<double, double> timeIt(int repeats, F f) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < repeats; ++i) {
        const double c0 = cpuSeconds();
        const auto t0 = Clock::now();
        f();
        wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        cpu.push_back(1e3 * (cpuSeconds() - c0));
    }
    return {median(wall), median(cpu)};
}

void conversionTable(const pickcell::Recording& rec, int block_rows,
                     pickcell::bench::JsonReport& report) {
    using namespace pickcell;
    const CellMapping m = cellMapping(rec.sensor_to_world, rec.cols, rec.missing_value);
    RangeMap map(rec.rows, rec.cols);
    map.row_info = rec.row_info;
    const RangeMap old_map = toRangeMap(rec);
    mapProfiles(m, rec.raw.data(), rec.row_info.data(), rec.rows, map.cells().data());
    std::printf("conversion of %d x %d, median of 15 (ms wall / cpu); mapProfiles %s toRangeMap\n",
                rec.rows, rec.cols, identical(map, old_map) ? "bit-identical to" : "DIFFERS from");
    const auto whole = timeIt(15, [&] {
        volatile auto n = toRangeMap(rec).size();
        (void)n;
    });
    const auto alloc = timeIt(15, [&] {
        volatile auto n = RangeMap(rec.rows, rec.cols).size();
        (void)n;
    });
    const auto all = timeIt(15, [&] {
        mapProfiles(m, rec.raw.data(), rec.row_info.data(), rec.rows, map.cells().data());
    });
    const std::size_t last = static_cast<std::size_t>(rec.rows - block_rows) * rec.cols;
    const auto one = timeIt(15, [&] {
        mapProfiles(m, &rec.raw[last], &rec.row_info[rec.rows - block_rows], block_rows,
                    &map.cells()[last]);
    });
    std::printf("  %-48s %7.2f / %7.2f\n", "toRangeMap, whole scan (old path, baseline)",
                whole.first, whole.second);
    std::printf("  %-48s %7.2f / %7.2f\n", "  of which RangeMap allocation + NaN fill", alloc.first,
                alloc.second);
    std::printf("  %-48s %7.2f / %7.2f\n", "mapProfiles, whole scan into a preallocated map",
                all.first, all.second);
    std::printf("  %-48s %7.2f / %7.2f\n", "mapProfiles, last block only (new path)", one.first,
                one.second);
    // Latency after the last block: the new path converts one block, the old the whole scan.
    report.add("scan to map after the last block",
               {{"rows", rec.rows}, {"cols", rec.cols}, {"block_rows", block_rows}},
               bench::method("mapProfiles, last block", one.first, one.second),
               {bench::method("toRangeMap, whole scan (old path)", whole.first, whole.second)});
}

struct Row {
    double line_rate_hz;
    int scans = 0, failed = 0, incomplete = 0;
    unsigned long lost_packets = 0;
    bool identical = true;  // every map equals toRangeMap(recording) bit for bit
    double profiles_per_s = 0, latency_median_ms = 0, latency_max_ms = 0, info_median_ms = 0;
    double cpu_ms_per_scan = 0;
};

Row run(double line_rate_hz, int scans) {
    using namespace pickcell;
    test::SyntheticScanSpec spec;
    spec.rows = 2000;
    spec.cols = 1280;
    spec.profile_rate_hz = line_rate_hz;
    const Recording rec = test::syntheticScan(spec);
    SimCameraParams sp = simCameraParamsFor(rec);
    sp.encoder_resolution_mm = spec.encoder_resolution_mm;
    SimCameraServer server(sp, [rec] { return rec; });

    AcquisitionParams a;
    a.profiles_per_block = 500;
    a.profiles_per_scan = 2000;
    a.profile_rate_hz = line_rate_hz;
    a.exposure_us = 20.0;
    a.trigger = "free";
    a.packet_size = 8192;
    ProfileCamera cam(a);
    Row row;
    row.line_rate_hz = line_rate_hz;
    if (!cam.open().ok()) {
        std::fprintf(stderr, "open failed: %s\n", cam.status().message.c_str());
        row.failed = scans;
        return row;
    }
    cam.grabScan();  // first scan: the socket buffer is applied on the first frame
    std::vector<double> latency, info;
    long profiles = 0;
    const double c0 = cpuSeconds();
    const auto t0 = Clock::now();
    for (int i = 0; i < scans; ++i) {
        ScanResult s = cam.grabScan();
        row.incomplete += s.stats.incomplete_buffers;
        row.lost_packets += s.stats.lost_packets;
        if (!s.ok()) {
            ++row.failed;
            continue;
        }
        latency.push_back(s.stats.last_block_to_map_ms);
        info.push_back(s.stats.last_block_info_ms);
        profiles += s.map.rows();
        ++row.scans;
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    row.cpu_ms_per_scan = 1e3 * (cpuSeconds() - c0) / std::max(1, scans);
    // One more scan, checked outside the timed loop: checking inside would stall the client
    // long enough to lose the next scan's blocks.
    const ScanResult check = cam.grabScan();
    row.identical = check.ok() && identical(check.map, toRangeMap(check.recording));
    row.profiles_per_s = profiles / seconds;
    row.latency_median_ms = median(latency);
    row.latency_max_ms = latency.empty() ? 0.0 : *std::max_element(latency.begin(), latency.end());
    row.info_median_ms = median(info);
    return row;
}

}  // namespace

int main(int argc, char** argv) {
    pickcell::bench::JsonReport report("acquisition_bench", argc, argv);
    if (!enterLoopbackOnlyNamespace()) {
        std::fprintf(stderr, "acquisition_bench: cannot enter a network namespace (root?)\n");
        return 1;
    }
    const int scans = argc > 1 ? std::atoi(argv[1]) : 20;
    pickcell::test::SyntheticScanSpec spec;
    spec.rows = 2000;
    spec.cols = 1280;
    conversionTable(pickcell::test::syntheticScan(spec), 500, report);
    std::printf("\nscans of 1280 x 2000 profiles, blocks of 500, free-running, %d scans each\n",
                scans);
    std::printf("%-10s %6s %6s %11s %10s %8s %10s %8s %9s %11s %10s\n", "line rate", "scans",
                "failed", "profiles/s", "incomplete", "lost pkt", "latency ms", "max ms", "info ms",
                "cpu ms/scan", "identical");
    bool ok = true;
    for (double rate : {10000.0, 20000.0, 25000.0}) {  // 10 kHz: the baseline
        const Row r = run(rate, scans);
        std::printf("%-10.0f %6d %6d %11.0f %10d %8lu %10.2f %8.2f %9.2f %11.1f %10s\n",
                    r.line_rate_hz, r.scans, r.failed, r.profiles_per_s, r.incomplete,
                    r.lost_packets, r.latency_median_ms, r.latency_max_ms, r.info_median_ms,
                    r.cpu_ms_per_scan, r.identical ? "yes" : "NO");
        ok = ok && r.identical;
        report.add("GigE Vision acquisition at " +
                       std::to_string(static_cast<int>(r.line_rate_hz)) + " Hz",
                   {{"rows", 2000}, {"cols", 1280}, {"scans", r.scans}},
                   pickcell::bench::method("ProfileCamera, latency last block to map",
                                           r.latency_median_ms, NAN,
                                           {{"profiles_per_s", r.profiles_per_s},
                                            {"incomplete", r.incomplete},
                                            {"failed", r.failed},
                                            {"identical_to_recording", r.identical}}));
    }
    return ok ? 0 : 1;
}
