#pragma once
// --config, --templates and --plate: the files of a cell that every command
// running pick cycles (cycle, replay) reads the same way.
#include <CLI/CLI.hpp>
#include <string>

#include "app/cell/pick_cycle.h"
#include "app/cell_config.h"

namespace pickcell {

struct CellFiles {
    std::string config;     // cell.yaml; empty = the defaults
    std::string templates;  // template database folder
    std::string plate;      // plate model
};

// Adds --config (optional) and --templates, --plate (required) to `command`.
void addCellFileOptions(CLI::App& command, CellFiles& files);

// cell.yaml, or the defaults when `path` is empty. Throws ConfigError.
CellConfig loadConfigOrDefaults(const std::string& path);

// The templates, the plate model and the calibration that `config` references
// (cellCalibration). Throws FileError naming the file, ConfigError.
CellModels loadCellModels(const CellFiles& files, const CellConfig& config);

}  // namespace pickcell
