// `pickcell template ...`: author and inspect the template database.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "app/cell/cell_calibration.h"
#include "app/cell/part_templates.h"
#include "app/cell/pick_cycle.h"
#include "app/cell/template_check.h"
#include "app/commands/command.h"
#include "core/cloud_io.h"
#include "core/error.h"
#include "sim/parts.h"

namespace pickcell {
namespace {

struct TemplateOptions {
    std::string db, part, from, plate, config, mesh, faces = "stable", symmetry = "none";
    int cluster = -1, id = 0, yaws = FaceSearchParams{}.yaws_per_face;
    std::vector<std::string> grasps;
    uint64_t seed = 1;
    double error_margin_mm = TemplateCheckParams{}.error_margin_mm;
};

// The cluster of a teaching recording, the given one or the only selected
// one, with its fragments.
int addFromRecording(const TemplateOptions& o) {
    const CellConfig config = o.config.empty() ? CellConfig{} : loadCellConfig(o.config);
    // Taught in the calibrated frame the cycle will see.
    const RangeMap map = calibratedMap(loadRangeMap(o.from), cellCalibration(config));
    const SegmentationResult seg =
        segment(map, loadPlateModel(o.plate), segmentationParams(config));
    if (!seg.ok) throw Error("template add: segmentation failed: " + seg.message);
    std::vector<int> selected;
    for (std::size_t k = 0; k < seg.clusters.size(); ++k) {
        if (seg.clusters[k].selected) selected.push_back(static_cast<int>(k));
    }
    int k = o.cluster;
    if (k < 0) {
        if (selected.size() != 1) {
            spdlog::error(
                "template add: the recording has {} selected clusters; choose one with "
                "--cluster K (0..{})",
                selected.size(), selected.empty() ? 0 : selected.size() - 1);
            return kExitUsage;
        }
        k = selected.front();
    } else if (k >= static_cast<int>(selected.size())) {
        spdlog::error("template add: --cluster {} but the recording has {} selected clusters", k,
                      selected.size());
        return kExitUsage;
    } else {
        k = selected[static_cast<std::size_t>(k)];
    }
    // With its fragments (the clusters under it and nothing else): in a scan
    // of one part those are its own pieces, split off at its own step (a knob
    // on its side at its neck), and a template of one piece would be a part
    // crowded by itself.
    const SegmentedCluster& taught = seg.clusters[static_cast<std::size_t>(k)];
    std::vector<const CellIndices*> pieces = {&taught.cells};
    for (int f : taught.fragments) pieces.push_back(&seg.clusters[static_cast<std::size_t>(f)].cells);
    TemplateEntry e;
    e.tmpl.part = o.part;
    e.tmpl.map = cutCluster(map, cellUnion(pieces));
    const auto sym = parseSymmetry(o.symmetry);
    if (!sym) throw ConfigError("--symmetry must be none, cN:axis or continuous:axis");
    e.tmpl.symmetry = *sym;
    for (const std::string& g : o.grasps) {
        const auto pose = parseGrasp(g);
        if (!pose) throw ConfigError("--grasp '" + g + "' is not x,y,z,roll,pitch,yaw");
        e.tmpl.grasps.push_back(*pose);
    }
    e.source = o.from;
    TemplateDatabase db = TemplateDatabase::openOrCreate(o.db);
    const int id = db.add(e);
    std::cout << "template " << id << " of '" << o.part << "': " << countValid(e.tmpl.map)
              << " points from cluster " << k
              << (taught.fragments.empty()
                      ? std::string()
                      : " and its " + std::to_string(taught.fragments.size()) + " fragment(s)")
              << " of " << o.from << " -> " << o.db << "\n";
    return kExitOk;
}

int addFromMesh(const TemplateOptions& o) {
    const CellConfig config = o.config.empty() ? CellConfig{} : loadCellConfig(o.config);
    const sim::PartModel part = sim::loadPart(o.part, o.mesh);
    const sim::SensorParams sensor;
    const PlateFit plate = simulatedPlate(sensor, config.plate, o.seed);
    if (!plate.ok) throw Error("template from-mesh: " + plate.message);
    FaceSearchParams faces;
    faces.yaws_per_face = o.yaws;
    if (o.faces == "all") {
        faces.max_faces = 100;
        faces.min_face_share = faces.min_rolling_face_share = 0.0;
    }
    const PartTemplatesResult r =
        partTemplates(part, sensor, plate.model, segmentationParams(config), faces, o.seed);
    if (!r.ok) throw Error("template from-mesh: " + r.message);
    TemplateDatabase db = TemplateDatabase::openOrCreate(o.db);
    for (const PartTemplate& t : r.templates) {
        TemplateEntry e = t.entry;
        e.source = o.mesh;
        const int id = db.add(e);
        std::cout << "template " << id << " of '" << o.part << "' (" << e.face
                  << "): " << countValid(e.tmpl.map) << " points\n";
    }
    std::cout << r.message << " -> " << o.db << "\n";
    return kExitOk;
}

int list(const TemplateOptions& o) {
    const TemplateDatabase db = TemplateDatabase::open(o.db);
    std::printf("%4s  %-16s %-28s %8s  %-14s %s\n", "id", "part", "face", "points", "symmetry",
                "grasps");
    for (const TemplateEntry& e : db.entries()) {
        std::printf("%4d  %-16s %-28s %8zu  %-14s %zu\n", e.tmpl.id, e.tmpl.part.c_str(),
                    e.face.c_str(), templatePoints(e.tmpl).size(),
                    toString(e.tmpl.symmetry).c_str(), e.tmpl.grasps.size());
    }
    return kExitOk;
}

int show(const TemplateOptions& o) {
    const TemplateDatabase db = TemplateDatabase::open(o.db);
    for (const TemplateEntry& e : db.entries()) {
        if (e.tmpl.id != o.id) continue;
        std::cout << "id " << e.tmpl.id << "\npart " << e.tmpl.part << "\nfile " << e.file
                  << "\nface " << e.face << "\nsymmetry " << toString(e.tmpl.symmetry)
                  << "\npoints " << templatePoints(e.tmpl).size() << "\nmap " << e.tmpl.map.cols()
                  << " x " << e.tmpl.map.rows() << "\nsource " << e.source << "\ncreated "
                  << e.created << " (pickcell " << e.pickcell_version << ")\n";
        for (const Eigen::Isometry3d& g : e.tmpl.grasps)
            std::cout << "grasp " << formatGrasp(g) << "\n";
        return kExitOk;
    }
    spdlog::error("template show: no template {} in {}", o.id, o.db);
    return kExitFailure;
}

// Every template against every other (app/cell/template_check.h); exit 1 when
// a pair of different parts could be confused or a template misses itself.
int check(const TemplateOptions& o) {
    const CellConfig config = o.config.empty() ? CellConfig{} : loadCellConfig(o.config);
    const TemplateDatabase db = TemplateDatabase::open(o.db);
    TemplateCheckParams params;
    params.error_margin_mm = o.error_margin_mm;
    const TemplateCheckResult r = checkTemplates(db.templates(), config.matching, params);
    if (!r.ok) {
        spdlog::error("template check: {}", r.message);
        return kExitFailure;
    }
    const auto name = [&](int k) {
        const Template& t = db.entries()[static_cast<std::size_t>(k)].tmpl;
        return t.part + "#" + std::to_string(t.id);
    };
    std::printf("%-24s %-24s %8s %8s  %s\n", "scene", "aligned", "OF %", "EF mm", "verdict");
    for (const TemplatePairCheck& c : r.self) {
        const bool weak = !(c.overlap_percent >= params.self_min_overlap_percent &&
                            c.error_mm <= params.self_max_error_mm);
        std::printf("%-24s %-24s %8.1f %8.3f  %s\n", name(c.scene).c_str(), "(itself)",
                    c.overlap_percent, c.error_mm, weak ? "WEAK: does not match itself" : "ok");
    }
    for (const TemplatePairCheck& c : r.pairs) {
        if (!c.candidate) continue;  // far apart: not worth a line
        std::printf("%-24s %-24s %8.1f %8.3f  %s\n", name(c.scene).c_str(), name(c.aligned).c_str(),
                    c.overlap_percent, c.error_mm,
                    c.ambiguous ? "AMBIGUOUS" : "candidate, same part or clearly worse");
    }
    std::cout << r.message << "\n";
    if (r.ambiguous_pairs > 0 || r.weak_templates > 0) {
        spdlog::error("template check: {}: the cell could confuse these parts", r.message);
        return kExitFailure;
    }
    return kExitOk;
}

}  // namespace

Command addTemplateCommand(CLI::App& app) {
    auto o = std::make_shared<TemplateOptions>();
    Command cmd;
    cmd.parser = app.add_subcommand("template", "Author and inspect the template database");
    cmd.parser->require_subcommand(1);
    auto db_option = [&](CLI::App* sub) {
        sub->add_option("--db", o->db, "Database folder")->required();
    };

    CLI::App* add = cmd.parser->add_subcommand("add", "Teach a template from a recording");
    db_option(add);
    add->add_option("--part", o->part, "Part name")->required();
    add->add_option("--from", o->from, "Recording (or PCD / SICK JSON) of the part")->required();
    add->add_option("--plate", o->plate, "Plate model (pickcell calibrate plate)")
        ->required()
        ->check(CLI::ExistingFile);
    add->add_option("--cluster", o->cluster,
                    "Selected cluster to take, with its fragments (default: the only one)");
    add->add_option("--grasp", o->grasps, "Grasp x,y,z,roll,pitch,yaw (mm, deg); repeatable");
    add->add_option("--symmetry", o->symmetry, "none | cN:axis | continuous:axis")
        ->capture_default_str();
    add->add_option("--config", o->config, "cell.yaml (segmentation sections)")
        ->check(CLI::ExistingFile);

    CLI::App* mesh = cmd.parser->add_subcommand(
        "from-mesh",
        "Templates of every stable face of a CAD mesh, scanned by the simulated sensor");
    db_option(mesh);
    mesh->add_option("--part", o->part, "Part name")->required();
    mesh->add_option("--mesh", o->mesh, "PLY or STL mesh in mm")
        ->required()
        ->check(CLI::ExistingFile);
    mesh->add_option("--faces", o->faces, "stable: the most frequent faces; all: every face found")
        ->check(CLI::IsMember({"stable", "all"}))
        ->capture_default_str();
    mesh->add_option("--yaws", o->yaws,
                     "Scans per face, turned about the vertical (fewer if a vertical symmetry "
                     "makes them alike)")
        ->check(CLI::Range(1, 36))
        ->capture_default_str();
    mesh->add_option("--seed", o->seed, "Seed of the drops")->capture_default_str();
    mesh->add_option("--config", o->config, "cell.yaml")->check(CLI::ExistingFile);

    CLI::App* list_cmd = cmd.parser->add_subcommand("list", "List the templates");
    db_option(list_cmd);
    CLI::App* show_cmd = cmd.parser->add_subcommand("show", "Show one template");
    db_option(show_cmd);
    show_cmd->add_option("--id", o->id, "Template id")->required();
    CLI::App* check_cmd = cmd.parser->add_subcommand(
        "check", "Align every template to every other; flag pairs of parts that would be confused");
    db_option(check_cmd);
    check_cmd->add_option("--config", o->config, "cell.yaml (matching section)")
        ->check(CLI::ExistingFile);
    check_cmd
        ->add_option("--error-margin", o->error_margin_mm,
                     "Another part's EF within this of the template's own is ambiguous, mm")
        ->capture_default_str();
    CLI::App* remove = cmd.parser->add_subcommand("remove", "Remove one template");
    db_option(remove);
    remove->add_option("--id", o->id, "Template id")->required();

    cmd.run = [=]() -> int {
        if (add->parsed()) return addFromRecording(*o);
        if (mesh->parsed()) return addFromMesh(*o);
        if (list_cmd->parsed()) return list(*o);
        if (show_cmd->parsed()) return show(*o);
        if (check_cmd->parsed()) return check(*o);
        if (remove->parsed()) {
            TemplateDatabase db = TemplateDatabase::open(o->db);
            db.remove(o->id);
            std::cout << "removed template " << o->id << " from " << o->db << "\n";
            return kExitOk;
        }
        return kExitUsage;
    };
    return cmd;
}

}  // namespace pickcell
