// Rendering speed of the simulated profile camera: profiles/s for a
// 1280-wide, 2000-profile scan of a 20-part pile, against the baseline of
// the same scan of the empty plate, ideal and with every imperfection.
//   sim_render_bench [repeats=3] [seed=1]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "sim/physics.h"
#include "sim/render.h"

namespace {

using namespace pickcell::sim;

double medianSeconds(const Scene& scene, const PartLibrary& lib, const SensorParams& p,
                     uint64_t seed, int repeats) {
    std::vector<double> t;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const RenderResult r = render(scene, lib, p, seed);
        const auto t1 = std::chrono::steady_clock::now();
        if (!r.ok) {
            std::fprintf(stderr, "render failed: %s\n", r.message.c_str());
            std::exit(1);
        }
        t.push_back(std::chrono::duration<double>(t1 - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    const int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
    const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
    const PartLibrary lib = PartLibrary::standard();
    DropParams drop;
    drop.parts = 20;
    const auto s0 = std::chrono::steady_clock::now();
    const SceneResult pile = generateScene(lib, drop, seed);
    const double sim_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    SensorParams p;
    p.columns = 1280;
    p.profiles = 2000;
    p.x_spacing_mm = 0.15;
    p.y_spacing_mm = 0.096;  // 2000 profiles over the 192 mm field
    Scene empty = pile.scene;
    empty.parts.clear();
    std::printf("scene: %s (%.2f s wall)\n", pile.message.c_str(), sim_s);
    std::printf("%-28s %8s %10s %12s\n", "case", "parts", "median s", "profiles/s");
    const struct {
        const char* name;
        const Scene* scene;
        SensorParams params;
    } cases[] = {{"empty plate, ideal (base)", &empty, idealSensor(p)},
                 {"20-part pile, ideal", &pile.scene, idealSensor(p)},
                 {"20-part pile, all effects", &pile.scene, p}};
    for (const auto& c : cases) {
        const double s = medianSeconds(*c.scene, lib, c.params, seed, repeats);
        std::printf("%-28s %8zu %10.3f %12.0f\n", c.name, c.scene->parts.size(), s, p.profiles / s);
    }
    return 0;
}
