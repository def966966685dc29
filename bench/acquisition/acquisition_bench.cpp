// Sustained acquisition from the simulated camera over GigE Vision on loopback:
// scans of 1280 x 2000 profiles, free-running, at several line rates. Reports achieved
// profiles/s, incomplete blocks, lost packets and the latency from the last block's
// arrival to the finished range map. Runs in its own loopback-only network namespace.
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "acquisition/profile_camera.h"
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

struct Row {
    double line_rate_hz;
    int scans = 0, failed = 0, incomplete = 0;
    unsigned long lost_packets = 0;
    double profiles_per_s = 0, latency_median_ms = 0, latency_max_ms = 0;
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
    std::vector<double> latency;
    long profiles = 0;
    const auto t0 = Clock::now();
    for (int i = 0; i < scans; ++i) {
        const ScanResult s = cam.grabScan();
        row.incomplete += s.stats.incomplete_buffers;
        row.lost_packets += s.stats.lost_packets;
        if (!s.ok()) {
            ++row.failed;
            continue;
        }
        const auto m0 = Clock::now();
        const RangeMap map = toRangeMap(s.recording);
        const double map_ms =
            std::chrono::duration<double, std::milli>(Clock::now() - m0).count();
        latency.push_back(s.stats.last_block_to_map_ms + map_ms);
        profiles += map.rows();
        ++row.scans;
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    row.profiles_per_s = profiles / seconds;
    std::sort(latency.begin(), latency.end());
    if (!latency.empty()) {
        row.latency_median_ms = latency[latency.size() / 2];
        row.latency_max_ms = latency.back();
    }
    return row;
}

}  // namespace

int main(int argc, char** argv) {
    if (!enterLoopbackOnlyNamespace()) {
        std::fprintf(stderr, "acquisition_bench: cannot enter a network namespace (root?)\n");
        return 1;
    }
    const int scans = argc > 1 ? std::atoi(argv[1]) : 20;
    std::printf("scans of 1280 x 2000 profiles, blocks of 500, free-running, %d scans each\n",
                scans);
    std::printf("%-12s %8s %8s %12s %11s %9s %14s %11s\n", "line rate", "scans", "failed",
                "profiles/s", "incomplete", "lost pkt", "latency med ms", "max ms");
    for (double rate : {10000.0, 20000.0, 25000.0}) {  // 10 kHz: the baseline
        const Row r = run(rate, scans);
        std::printf("%-12.0f %8d %8d %12.0f %11d %9lu %14.2f %11.2f\n", r.line_rate_hz, r.scans,
                    r.failed, r.profiles_per_s, r.incomplete, r.lost_packets,
                    r.latency_median_ms, r.latency_max_ms);
    }
    return 0;
}
