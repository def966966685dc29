// `pickcell calibrate plate`: the plate model from an empty-plate scan.
#include <spdlog/spdlog.h>

#include <iostream>

#include "app/cell_config.h"
#include "app/commands/command.h"
#include "core/cloud_io.h"
#include "segmentation/plate.h"

namespace pickcell {

Command addCalibrateCommand(CLI::App& app) {
    struct Options {
        std::string scan, out = "plate.yaml", config;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser =
        app.add_subcommand("calibrate", "Calibrate the cell (plate; sensor and robot to come)");
    cmd.parser->require_subcommand(1);
    CLI::App* plate =
        cmd.parser->add_subcommand("plate", "Fit the plate model to an empty-plate scan");
    plate->add_option("--scan", opt->scan, "Recording (or PCD / SICK JSON) of the empty plate")
        ->required();
    plate->add_option("--out", opt->out, "Plate model file to write")->capture_default_str();
    plate->add_option("--config", opt->config, "cell.yaml (its plate section)")
        ->check(CLI::ExistingFile);
    cmd.run = [opt, plate]() -> int {
        if (!plate->parsed()) return kExitUsage;
        const CellConfig config = opt->config.empty() ? CellConfig{} : loadCellConfig(opt->config);
        const PlateFit fit = fitPlate(loadRangeMap(opt->scan), config.plate);
        if (!fit.ok) {
            spdlog::error("calibrate plate: {}", fit.message);
            return kExitFailure;
        }
        savePlateModel(fit.model, opt->out);
        const PlateModel& m = fit.model;
        std::cout << "plate (" << m.method << "): normal (" << m.normal[0] << ", " << m.normal[1]
                  << ", " << m.normal[2] << "), offset " << m.offset_mm << " mm, z_max "
                  << m.z_max_mm << " mm, rms " << m.rms_mm << " mm over " << m.inliers << " of "
                  << m.valid_cells << " cells -> " << opt->out << "\n";
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
