#include <spdlog/spdlog.h>

#include "acquisition/profile_camera.h"
#include "app/cell_config.h"
#include "app/commands/command.h"
#include "core/recording.h"

namespace pickcell {

Command addScanCommand(CLI::App& app) {
    struct Options {
        std::string camera;
        std::string config;
        std::string out;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand("scan", "Acquire one scan from a GigE Vision profile camera");
    cmd.parser->add_option("--camera", opt->camera,
                           "Camera IPv4 address (overrides acquisition.address)");
    cmd.parser->add_option("--config", opt->config, "cell.yaml (its acquisition section)")
        ->check(CLI::ExistingFile);
    cmd.parser->add_option("--out", opt->out, "Recording folder to write")->required();
    cmd.run = [opt]() -> int {
        CellConfig config = opt->config.empty() ? CellConfig{} : loadCellConfig(opt->config);
        if (!opt->camera.empty()) config.acquisition.address = opt->camera;
        ProfileCamera camera(config.acquisition);
        const CameraStatus status = camera.open();
        if (!status.ok()) {
            spdlog::error("scan: {}", status.message);
            return status.code == CameraStatus::Code::kBadConfig ? kExitUsage : kExitFailure;
        }
        spdlog::info("camera {} {} serial {} firmware {} at {}", camera.identity().vendor,
                     camera.identity().model, camera.identity().serial, camera.identity().firmware,
                     camera.identity().address);
        const ScanResult scan = camera.grabScan();
        if (!scan.ok()) {
            spdlog::error(
                "scan: {} (attempts {}, incomplete buffers {}, lost blocks {}, "
                "timeouts {})",
                scan.message, scan.stats.attempts, scan.stats.incomplete_buffers,
                scan.stats.lost_blocks, scan.stats.timeouts);
            return kExitFailure;
        }
        saveRecording(scan.recording, opt->out);
        spdlog::info("scan: {} profiles x {} columns in {} blocks ({} lost packets) -> {}",
                     scan.recording.rows, scan.recording.cols, scan.stats.blocks,
                     scan.stats.lost_packets, opt->out);
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
