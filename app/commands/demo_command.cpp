// `pickcell demo`: what `make demo` runs. It grows with the modules into one
// full pick cycle; today it exercises the foundation end to end: a synthetic
// scan is written as a recording, read back, checked bit for bit and exported.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "app/commands/command.h"
#include "core/cloud_io.h"
#include "core/recording.h"

namespace pickcell {
namespace {

// A plate at z = 0 carrying a 20 x 30 x 8 mm box and a 10 mm-radius cylinder
// lying along y, sampled like the paper's sensor (6 points/mm in x, 10
// profiles/mm in y, 0.06 mm per count in z). Raw values start at 1000 counts
// so the plate is not confused with the missing value 0.
Recording syntheticScan() {
    Recording rec;
    rec.cols = 360;   // 60 mm
    rec.rows = 500;   // 50 mm
    rec.sensor_to_world.x = {1.0 / 6.0, 0.0};
    rec.sensor_to_world.z = {0.06, -60.0};
    rec.scan.y_spacing_mm = 0.1;
    rec.scan.trigger = "software";
    rec.camera = {"pickcell", "synthetic", "demo-0001", "none", ""};
    rec.raw.assign(static_cast<std::size_t>(rec.rows) * rec.cols, 0);
    rec.row_info.resize(rec.rows);
    for (int r = 0; r < rec.rows; ++r) {
        const double y = 0.1 * r;
        rec.row_info[r] = {y, r / 5000.0, 10 * r};
        for (int c = 0; c < rec.cols; ++c) {
            const double x = c / 6.0;
            double z = 0.0;
            if (x >= 5 && x < 25 && y >= 10 && y < 40) z = 8.0;  // box
            const double dx = x - 42.0;
            if (std::abs(dx) < 10.0 && y >= 5 && y < 45) z = std::max(z, std::sqrt(100.0 - dx * dx));
            const bool shadow = x >= 25 && x < 26.5 && y >= 10 && y < 40;  // laser shadow of the box
            rec.raw[static_cast<std::size_t>(r) * rec.cols + c] =
                shadow ? 0 : static_cast<uint16_t>(std::lround((z + 60.0) / 0.06));
        }
    }
    return rec;
}

}  // namespace

Command addDemoCommand(CLI::App& app) {
    auto out_dir = std::make_shared<std::string>("demo-out");
    Command cmd;
    cmd.parser = app.add_subcommand("demo", "Run the built-in demonstration (what 'make demo' runs)");
    cmd.parser->add_option("--out", *out_dir, "Output folder")->capture_default_str();
    cmd.run = [out_dir]() -> int {
        namespace fs = std::filesystem;
        const fs::path out(*out_dir);
        const Recording rec = syntheticScan();
        const std::string rec_dir = (out / "recording").string();
        saveRecording(rec, rec_dir);
        const RangeMap original = toRangeMap(rec);
        const RangeMap replayed = toRangeMap(loadRecording(rec_dir));
        if (!identical(original, replayed)) {
            spdlog::error("demo: the recording did not reproduce the range map bit for bit");
            return kExitFailure;
        }
        savePly(replayed, {}, (out / "scene.ply").string());
        savePcd(replayed, (out / "scene.pcd").string());
        std::cout << "pickcell demo (foundation stage: acquisition, segmentation and matching "
                     "are not built yet)\n"
                  << "  synthetic scan        " << rec.cols << " x " << rec.rows << " cells, "
                  << countValid(replayed) << " valid\n"
                  << "  recording             " << rec_dir << " (reloaded bit for bit)\n"
                  << "  exports               " << (out / "scene.ply").string() << ", "
                  << (out / "scene.pcd").string() << "\n";
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
