#include "app/cell/pick_cycle.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/cell/overlay.h"
#include "app/server/protocol.h"
#include "core/atomic_file.h"
#include "core/cloud_io.h"
#include "core/error.h"
#include "matching/pose.h"

namespace fs = std::filesystem;

namespace pickcell {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double round4(double v) { return std::round(v * 1e4) / 1e4; }

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
    const Eigen::Vector3d rpy = rollPitchYaw(T.rotation());
    nlohmann::json m = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m.push_back(round4(T.matrix()(r, c)));
    }
    return {{"x", round4(T.translation().x())},
            {"y", round4(T.translation().y())},
            {"z", round4(T.translation().z())},
            {"roll_deg", round4(rpy[0] * kRadToDeg)},
            {"pitch_deg", round4(rpy[1] * kRadToDeg)},
            {"yaw_deg", round4(rpy[2] * kRadToDeg)},
            {"matrix", m}};
}

}  // namespace

SegmentationParams segmentationParams(const CellConfig& config) {
    SegmentationParams p;
    p.plate = config.plate;
    p.filter = config.filter;
    p.clustering = config.clustering;
    p.selection = config.selection;
    p.restoration = config.restoration;
    return p;
}

CellModels modelsFrom(const TemplateDatabase& db, const PlateModel& plate) {
    CellModels m;
    m.plate = plate;
    for (const TemplateEntry& e : db.entries()) {
        m.templates.push_back(e.tmpl);
        m.T_template_model.push_back(e.tmpl.T_template_model);
    }
    return m;
}

namespace {

// A selected cluster matched together with pieces of its part (fragments, or
// touching clusters under join_neighbours) becomes their union (cells, box,
// mean z); the pieces point to it. Everything after matching (result.json,
// overlay, evaluation) then sees the part as one cluster.
void joinMatchedPieces(const RangeMap& map, const std::vector<int>& unselected_cluster,
                       CycleOutcome& out) {
    std::vector<SegmentedCluster>& clusters = out.segmentation.clusters;
    for (std::size_t m = 0; m < out.matching.clusters.size(); ++m) {
        const ClusterMatch& cm = out.matching.clusters[m];
        if (cm.reviewed >= 0) continue;  // reviewed clusters come after the selected ones
        std::vector<int> piece_clusters;
        if (cm.joined_fragments) {
            const std::vector<int>& f =
                clusters[static_cast<std::size_t>(out.selected[m])].fragments;
            piece_clusters.insert(piece_clusters.end(), f.begin(), f.end());
        }
        for (int j : cm.joined_clusters)
            piece_clusters.push_back(out.selected[static_cast<std::size_t>(j)]);
        for (int h : cm.joined_unselected)
            piece_clusters.push_back(unselected_cluster[static_cast<std::size_t>(h)]);
        if (piece_clusters.empty()) continue;
        const int k = out.selected[m];
        SegmentedCluster& c = clusters[static_cast<std::size_t>(k)];
        std::vector<const CellIndices*> pieces = {&c.cells};
        for (int f : piece_clusters) {
            SegmentedCluster& piece = clusters[static_cast<std::size_t>(f)];
            piece.joined_into = k;
            pieces.push_back(&piece.cells);
        }
        c.cells = cellUnion(pieces);
        c.box = boundingBox(map, c.cells);
        c.mean_z_mm = meanZ(map, c.cells);
    }
}

}  // namespace

CycleOutcome runPickCycle(const RangeMap& map, const CellModels& models, const CellConfig& config,
                          const std::string& source) {
    CycleOutcome out;
    out.report.source = source;
    out.report.calibration = models.calibration;
    if (map.empty()) {
        out.message = out.report.error = "empty range map";
        return out;
    }
    out.segmentation = segment(map, models.plate, segmentationParams(config));
    out.report.stage_ms["plate"] = out.segmentation.ms.plate;
    out.report.stage_ms["filter"] = out.segmentation.ms.filter;
    out.report.stage_ms["clustering"] = out.segmentation.ms.clustering;
    out.report.stage_ms["selection"] = out.segmentation.ms.selection;
    out.report.stage_ms["restoration"] = out.segmentation.ms.restoration;
    if (!out.segmentation.ok) {
        out.message = out.report.error = "segmentation failed: " + out.segmentation.message;
        return out;
    }
    // Only selected clusters are matched: an occluded part is never a pick.
    // The unselected ones go along: a selected cluster's fragments may be the
    // rest of its part, and a piece of a part under another cluster makes
    // that part covered (matching/match.h).
    const std::vector<SegmentedCluster>& clusters = out.segmentation.clusters;
    std::vector<CellIndices> selected;
    UnselectedClusters unselected;
    std::vector<int> unselected_index(clusters.size(), -1);  // cluster -> unselected
    std::vector<int>& unselected_cluster = out.unselected;   // unselected -> cluster
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        if (clusters[k].selected) {
            selected.push_back(clusters[k].cells);
            out.selected.push_back(static_cast<int>(k));
        } else {
            unselected_index[k] = static_cast<int>(unselected.cells.size());
            unselected_cluster.push_back(static_cast<int>(k));
            unselected.cells.push_back(clusters[k].cells);
        }
    }
    // Segmentation clusters (all unselected) as UnselectedClusters indices.
    auto asUnselected = [&](const std::vector<int>& ks) {
        std::vector<int> h;
        for (int f : ks) h.push_back(unselected_index[static_cast<std::size_t>(f)]);
        return h;
    };
    std::vector<int> selected_index(clusters.size(), -1);  // cluster -> selected
    for (std::size_t m = 0; m < out.selected.size(); ++m)
        selected_index[static_cast<std::size_t>(out.selected[m])] = static_cast<int>(m);
    for (int k : unselected_cluster) {
        const SegmentedCluster& c = clusters[static_cast<std::size_t>(k)];
        unselected.unselected_fragments_of.push_back(asUnselected(c.fragments));
        std::vector<int> over_selected, over_unselected;
        for (int o : c.occluded_by) {
            const std::size_t u = static_cast<std::size_t>(o);
            if (selected_index[u] >= 0)
                over_selected.push_back(selected_index[u]);
            else
                over_unselected.push_back(unselected_index[u]);
        }
        unselected.over_selected.push_back(std::move(over_selected));
        unselected.over_unselected.push_back(std::move(over_unselected));
    }
    for (int k : out.selected) {
        const SegmentedCluster& c = clusters[static_cast<std::size_t>(k)];
        unselected.fragments_of.push_back(asUnselected(c.fragments));
        std::vector<int> shared;  // under c and under others too
        for (int f : c.occludes) {
            if (clusters[static_cast<std::size_t>(f)].occluded_by.size() >= 2) shared.push_back(f);
        }
        unselected.shared_fragments_of.push_back(asUnselected(shared));
    }
    if (models.templates.empty()) {
        out.message = out.report.error = "no templates: the cell cannot identify any part";
        return out;
    }
    out.matching = matchClusters(map, selected, models.templates, config.matching, unselected);
    out.report.stage_ms["matching"] = out.matching.seconds * 1000.0;
    if (!out.matching.ok) {
        out.message = out.report.error = "matching failed: " + out.matching.message;
        return out;
    }
    joinMatchedPieces(map, unselected_cluster, out);
    // Reviewed clusters the matcher found in the clear join the selection.
    for (std::size_t m = selected.size(); m < out.matching.clusters.size(); ++m) {
        const int k = unselected_cluster[out.matching.clusters[m].reviewed];
        SegmentedCluster& c = out.segmentation.clusters[static_cast<std::size_t>(k)];
        c.selected = c.reviewed = true;
        out.selected.push_back(k);
    }
    int id = 0;
    for (const Pick& p : out.matching.picks) {
        RobotPick rp;
        rp.id = ++id;
        rp.part = p.part;
        rp.template_id = p.part + "#" + std::to_string(p.template_id);
        rp.overlap_percent = p.overlap_percent;
        rp.error_mm = p.error_mm;
        const std::size_t t = static_cast<std::size_t>(p.template_index);
        const Eigen::Isometry3d T_world_model =
            p.T_world_part * (t < models.T_template_model.size() ? models.T_template_model[t]
                                                                 : Eigen::Isometry3d::Identity());
        out.T_world_model.push_back(T_world_model);
        rp.T_robot_part = models.T_robot_world * T_world_model;
        for (const Eigen::Isometry3d& g : p.T_world_grasp) {
            rp.T_robot_grasps.push_back(models.T_robot_world * g);
        }
        out.report.picks.push_back(rp);
    }
    out.report.ok = out.ok = true;
    out.report.error.clear();
    out.message = std::to_string(out.report.picks.size()) + " picks from " +
                  std::to_string(selected.size()) + " selected of " +
                  std::to_string(out.segmentation.clusters.size()) + " clusters";
    return out;
}

void writeCycleOutputs(const CycleOutcome& outcome, const RangeMap& map,
                       const OutputParams& outputs, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw FileError(dir, "cannot create the output folder: " + ec.message());
    const SegmentationResult& seg = outcome.segmentation;

    const std::vector<int>& selected_index = outcome.selected;

    nlohmann::json clusters = nlohmann::json::array();
    std::vector<OverlayCluster> overlay_clusters(seg.clusters.size());
    for (std::size_t k = 0; k < seg.clusters.size(); ++k) {
        const SegmentedCluster& c = seg.clusters[k];
        // A joined fragment is drawn as part of the cluster it was joined to.
        if (c.joined_into < 0) overlay_clusters[k].cells = c.cells;
        overlay_clusters[k].state =
            c.selected ? OverlayCluster::State::kUnassigned : OverlayCluster::State::kOccluded;
        clusters.push_back({{"index", k},
                            {"cells", c.cells.size()},
                            {"selected", c.selected},
                            {"occluded_by", c.occluded_by},
                            {"mean_z_mm", round4(c.mean_z_mm)},
                            {"box", {c.box.row_min, c.box.col_min, c.box.row_max, c.box.col_max}}});
        if (c.joined_into >= 0) clusters[k]["joined_into"] = c.joined_into;
        if (c.reviewed) clusters[k]["reviewed"] = true;
    }
    for (std::size_t m = 0; m < outcome.matching.clusters.size(); ++m) {
        const ClusterMatch& cm = outcome.matching.clusters[m];
        const int k = selected_index[m];
        clusters[k]["assigned"] = cm.assigned;
        clusters[k]["reason"] = cm.reason;
        if (cm.assigned) {
            overlay_clusters[k].state = cm.withheld() || cm.same_part_as >= 0
                                            ? OverlayCluster::State::kOccluded
                                            : OverlayCluster::State::kPicked;
            clusters[k]["covered"] = cm.covered;
            clusters[k]["at_edge"] = cm.at_edge;
            clusters[k]["pose_uncertain"] = cm.pose_uncertain;
            clusters[k]["covered_cells"] = cm.pick.covered_cells;
            clusters[k]["part"] = cm.pick.part;
            clusters[k]["overlap_percent"] = round4(cm.pick.overlap_percent);
            clusters[k]["error_mm"] = round4(cm.pick.error_mm);
            if (outputs.disparity_maps) {
                const std::string png = "disparity-" + std::to_string(k) + ".png";
                writeDisparityPng(cm.disparity, (fs::path(dir) / png).string());
                clusters[k]["disparity_map"] = png;
            }
        }
    }

    nlohmann::json picks = nlohmann::json::array();
    std::vector<OverlayPick> overlay_picks;
    for (std::size_t i = 0; i < outcome.report.picks.size(); ++i) {
        const RobotPick& rp = outcome.report.picks[i];
        const Pick& p = outcome.matching.picks[i];
        nlohmann::json grasps = nlohmann::json::array();
        for (const Eigen::Isometry3d& g : rp.T_robot_grasps) grasps.push_back(poseJson(g));
        picks.push_back({{"id", rp.id},
                         {"part", rp.part},
                         {"template", rp.template_id},
                         {"cluster", selected_index[p.cluster]},
                         {"overlap_percent", round4(rp.overlap_percent)},
                         {"error_mm", round4(rp.error_mm)},
                         {"d_xy_mm", round4(std::hypot(rp.T_robot_part.translation().x(),
                                                       rp.T_robot_part.translation().y()))},
                         {"T_world_template", poseJson(p.T_world_part)},
                         {"T_world_part", poseJson(outcome.T_world_model[i])},
                         {"T_robot_part", poseJson(rp.T_robot_part)},
                         {"grasps_robot", grasps}});
        overlay_picks.push_back({rp.id, outcome.T_world_model[i]});
    }
    nlohmann::json result = {{"ok", outcome.ok},
                             {"message", outcome.message},
                             {"source", outcome.report.source},
                             {"calibration", outcome.report.calibration},
                             {"rotation_convention", "R = Rz(yaw) Ry(pitch) Rx(roll), degrees"},
                             {"map", {{"rows", map.rows()}, {"cols", map.cols()}}},
                             {"clusters", clusters},
                             {"picks", picks},
                             {"timings", "timings.json"}};
    // result.json depends on the input and the configuration only (the same
    // scan gives the same bytes: replay compares them); wall-clock timings
    // differ run to run and go to their own file.
    writeFileAtomically((fs::path(dir) / "result.json").string(), result.dump(2) + "\n");
    const nlohmann::json timings = {{"stage_ms", nlohmann::json(outcome.report.stage_ms)}};
    writeFileAtomically((fs::path(dir) / "timings.json").string(), timings.dump(2) + "\n");

    if (outputs.overlay_png) {
        const cv::Mat img = renderOverlay(map, overlay_clusters, overlay_picks);
        const std::string path = (fs::path(dir) / "overlay.png").string();
        if (!cv::imwrite(path, img)) throw FileError(path, "cannot write the overlay image");
    }
    if (outputs.clusters_ply && !seg.clusters.empty()) {
        std::vector<CellIndices> cells;
        for (const SegmentedCluster& c : seg.clusters) cells.push_back(c.cells);
        savePly(map, cells, (fs::path(dir) / "clusters.ply").string());
    }
}

std::string pickTable(const CycleOutcome& outcome) {
    std::string out;
    char line[256];
    std::snprintf(line, sizeof line, "%3s %-14s %-16s %6s %6s %9s %9s %9s %8s %7s %7s %7s %s\n",
                  "id", "part", "template", "OF%", "EF mm", "T_x", "T_y", "T_z", "D_xy", "roll",
                  "pitch", "yaw", "grasps");
    out += line;
    for (const RobotPick& rp : outcome.report.picks) {
        const Eigen::Vector3d t = rp.T_robot_part.translation();
        const Eigen::Vector3d rpy = rollPitchYaw(rp.T_robot_part.rotation()) * kRadToDeg;
        const double d_xy = std::hypot(t.x(), t.y());  // D_xy of the pose in the table
        std::snprintf(line, sizeof line,
                      "%3d %-14.14s %-16.16s %6.1f %6.3f %9.3f %9.3f %9.3f %8.3f %7.2f %7.2f "
                      "%7.2f %zu\n",
                      rp.id, rp.part.c_str(), rp.template_id.c_str(), rp.overlap_percent,
                      rp.error_mm, t.x(), t.y(), t.z(), d_xy, rpy[0], rpy[1], rpy[2],
                      rp.T_robot_grasps.size());
        out += line;
    }
    return out;
}

}  // namespace pickcell
