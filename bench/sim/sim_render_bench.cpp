// Speed of the simulator: rendering (profiles/s of the simulated profile
// camera, ground truth included) and the rigid-body drops (ms to settle).
//   sim_render_bench [repeats=3] [seed=1]
// Wall time is what a user waits; process CPU time (all threads) is reported
// beside it because the machine is shared and wall time varies with load.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "common/bench_json.h"
#include "sim/physics.h"
#include "sim/render.h"

namespace {

using namespace pickcell::sim;

struct Timing {
    double wall_s = 0, cpu_s = 0;
};

// Medians over repeats of f(), wall and process CPU time.
template <class F>
Timing median(int repeats, F f) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        f();
        cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
        wall.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

Timing renderTime(const Scene& scene, const PartLibrary& lib, const SensorParams& p, uint64_t seed,
                  int repeats) {
    return median(repeats, [&] {
        const RenderResult r = render(scene, lib, p, seed);
        if (!r.ok) {
            std::fprintf(stderr, "render failed: %s\n", r.message.c_str());
            std::exit(1);
        }
    });
}

SceneResult drop(const PartLibrary& lib, const DropParams& d, uint64_t seed,
                 const std::vector<std::string>& kinds = {}) {
    SceneResult r = generateScene(lib, d, seed, kinds);
    if (!r.settled) std::fprintf(stderr, "warning: %s\n", r.message.c_str());
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    pickcell::bench::JsonReport report("sim_render_bench", argc, argv);
    const int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
    const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
    const PartLibrary lib = PartLibrary::standard();

    // Physics: piles of 10 and 20 parts, and every library part dropped alone.
    std::printf("%-34s %8s %10s %10s %10s\n", "physics case", "parts", "sim s", "wall ms",
                "cpu ms");
    SceneResult piles[2];
    const int pile_parts[2] = {10, 20};
    for (int i = 0; i < 2; ++i) {
        DropParams d;
        d.parts = pile_parts[i];
        const Timing t = median(repeats, [&] { piles[i] = drop(lib, d, seed); });
        std::printf("%-34s %8d %10.2f %10.0f %10.0f\n",
                    (std::to_string(d.parts) + "-part pile").c_str(), d.parts, piles[i].simulated_s,
                    1e3 * t.wall_s, 1e3 * t.cpu_s);
        report.add("physics, " + std::to_string(d.parts) + "-part pile", {{"parts", d.parts}},
                   pickcell::bench::method("Bullet drop", 1e3 * t.wall_s, 1e3 * t.cpu_s));
    }
    {
        DropParams d;
        d.parts = 1;
        d.placement = "separated";
        const std::vector<std::string> names = lib.names();
        double sim_s = 0;
        const Timing t = median(repeats, [&] {
            sim_s = 0;
            for (const std::string& n : names) sim_s += drop(lib, d, seed, {n}).simulated_s;
        });
        const double n = double(names.size());
        std::printf("%-34s %8d %10.2f %10.1f %10.1f\n", "single-part drop (mean of kinds)", 1,
                    sim_s / n, 1e3 * t.wall_s / n, 1e3 * t.cpu_s / n);
    }

    // Rendering: 1280 x 1280 (0.15 mm cells) of the 10-part pile and 1280 x
    // 2000 (0.15 x 0.096 mm) of the 20-part pile and of the empty plate.
    SensorParams wide;
    wide.columns = 1280;
    wide.x_spacing_mm = 0.15;
    wide.profiles = 1280;
    wide.y_spacing_mm = 0.15;
    SensorParams tall = wide;
    tall.profiles = 2000;
    tall.y_spacing_mm = 0.096;  // 2000 profiles over the 192 mm field
    Scene empty = piles[1].scene;
    empty.parts.clear();
    std::printf("\n%-34s %8s %10s %10s %12s\n", "render case (truth included)", "parts", "wall s",
                "cpu s", "profiles/s");
    const struct {
        const char* name;
        const Scene* scene;
        SensorParams params;
    } cases[] = {{"empty plate 1280x2000, ideal", &empty, idealSensor(tall)},
                 {"10-part 1280x1280, ideal", &piles[0].scene, idealSensor(wide)},
                 {"10-part 1280x1280, all effects", &piles[0].scene, wide},
                 {"20-part 1280x2000, ideal", &piles[1].scene, idealSensor(tall)},
                 {"20-part 1280x2000, all effects", &piles[1].scene, tall}};
    for (const auto& c : cases) {
        const Timing t = renderTime(*c.scene, lib, c.params, seed, repeats);
        std::printf("%-34s %8zu %10.3f %10.3f %12.0f\n", c.name, c.scene->parts.size(), t.wall_s,
                    t.cpu_s, c.params.profiles / t.wall_s);
        report.add(std::string("render, ") + c.name,
                   {{"parts", c.scene->parts.size()},
                    {"rows", c.params.profiles},
                    {"cols", c.params.columns}},
                   pickcell::bench::method("SimRanger (Embree)", 1e3 * t.wall_s, 1e3 * t.cpu_s));
    }
    return 0;
}
