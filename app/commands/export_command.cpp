#include <spdlog/spdlog.h>

#include <filesystem>

#include "app/commands/command.h"
#include "core/cloud_io.h"
#include "core/error.h"

namespace pickcell {
Command addExportCommand(CLI::App& app) {
    struct Options {
        std::string input, output, unit = "mm";
        std::vector<double> height_scale, height_offset;
        int missing = 0;
    };
    auto opt = std::make_shared<Options>();
    Command cmd;
    cmd.parser = app.add_subcommand(
        "export", "Convert a recording, organised PCD, SICK JSON or 16-bit height map to PLY/PCD");
    cmd.parser
        ->add_option("input", opt->input,
                     "Recording folder, .pcd, SICK .json, or 16-bit .png/.pgm height map")
        ->required();
    cmd.parser->add_option("-o,--out", opt->output, "Output file: .ply (coloured) or .pcd")
        ->required();
    cmd.parser->add_option("--unit", opt->unit, "Length unit of a PCD input")
        ->check(CLI::IsMember({"mm", "m"}));
    cmd.parser
        ->add_option("--height-scale", opt->height_scale,
                     "Height map: mm per column, per row, per count (3 numbers)")
        ->expected(3);
    cmd.parser
        ->add_option("--height-offset", opt->height_offset,
                     "Height map: x, y, z of cell (0, 0, value 0) in mm (3 numbers)")
        ->expected(3);
    cmd.parser->add_option("--missing", opt->missing, "Height map: raw value meaning no data")
        ->check(CLI::Range(0, 65535));
    cmd.run = [opt]() -> int {
        const std::string in_ext = lowerCaseExtension(opt->input);
        RangeMap map;
        if (in_ext == ".png" || in_ext == ".pgm") {
            if (opt->height_scale.size() != 3) {
                spdlog::error("export: a height-map image needs --height-scale SX SY SZ");
                return kExitUsage;
            }
            HeightMapScale s;
            const std::vector<double> off =
                opt->height_offset.empty() ? std::vector<double>{0, 0, 0} : opt->height_offset;
            s.x = {opt->height_scale[0], off[0]};
            s.y = {opt->height_scale[1], off[1]};
            s.z = {opt->height_scale[2], off[2]};
            s.missing_value = static_cast<uint16_t>(opt->missing);
            map = loadHeightMapImage(opt->input, s);
        } else {
            map = loadRangeMap(opt->input, opt->unit == "m" ? 1000.0 : 1.0);
        }
        const std::string out_ext = lowerCaseExtension(opt->output);
        if (out_ext == ".ply") {
            savePly(map, {}, opt->output);
        } else if (out_ext == ".pcd") {
            savePcd(map, opt->output);
        } else {
            spdlog::error("export: output must end in .ply or .pcd, got '{}'", opt->output);
            return kExitUsage;
        }
        spdlog::info("{}: {} x {} map, {} valid points -> {}", opt->input, map.cols(), map.rows(),
                     countValid(map), opt->output);
        return kExitOk;
    };
    return cmd;
}

}  // namespace pickcell
