#include "app/commands/cell_files.h"

#include "app/cell/cell_calibration.h"
#include "segmentation/plate.h"
#include "templates/template_db.h"

namespace pickcell {

void addCellFileOptions(CLI::App& command, CellFiles& files) {
    command.add_option("--config", files.config, "cell.yaml")->check(CLI::ExistingFile);
    command.add_option("--templates", files.templates, "Template database folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    command.add_option("--plate", files.plate, "Plate model (pickcell calibrate plate)")
        ->required()
        ->check(CLI::ExistingFile);
}

CellConfig loadConfigOrDefaults(const std::string& path) {
    return path.empty() ? CellConfig{} : loadCellConfig(path);
}

CellModels loadCellModels(const CellFiles& files, const CellConfig& config) {
    CellModels models =
        modelsFrom(TemplateDatabase::open(files.templates), loadPlateModel(files.plate));
    addCalibration(models, config);
    return models;
}

}  // namespace pickcell
