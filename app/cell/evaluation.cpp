#include "app/cell/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cell/truth_check.h"

namespace pickcell {
namespace {

// Cells of each part (by label) among `cells`.
std::map<int, int> partCounts(const sim::GroundTruth& truth, const CellIndices& cells) {
    std::map<int, int> counts;
    for (CellIndex i : cells) {
        const int label = truth.labels[static_cast<std::size_t>(i)];
        if (label >= 0) ++counts[label];
    }
    return counts;
}

bool isMerged(const std::map<int, int>& counts, double merged_share) {
    if (counts.size() < 2) return false;
    std::vector<int> n;
    int total = 0;
    for (const auto& [label, c] : counts) {
        n.push_back(c);
        total += c;
    }
    std::sort(n.rbegin(), n.rend());
    return n[1] >= merged_share * total;
}

nlohmann::json spreadJson(const Spread& s, bool with_max) {
    nlohmann::json j = {{"median", s.median}, {"p95", s.p95}};
    if (with_max) j["max"] = s.max;
    return j;
}

double ratio(int num, int den) { return den > 0 ? static_cast<double>(num) / den : 0.0; }

}  // namespace

std::vector<JudgedPick> judgePicks(const CycleOutcome& outcome, const sim::GroundTruth& truth,
                                   const EvaluationParams& params) {
    std::vector<JudgedPick> judged;
    for (std::size_t i = 0; i < outcome.matching.picks.size(); ++i) {
        const Pick& pick = outcome.matching.picks[i];
        const std::size_t k = static_cast<std::size_t>(outcome.selected[pick.cluster]);
        const PickCheck check = checkPick(truth, outcome.segmentation.clusters[k].cells, pick.part,
                                          outcome.T_world_model[i], params.tolerance);
        JudgedPick j;
        j.pick_id = i < outcome.report.picks.size() ? outcome.report.picks[i].id : 0;
        j.picked_as = pick.part;
        j.false_reason = check.reason;
        if (check.part >= 0) {
            const sim::PartTruth& gt = truth.parts[static_cast<std::size_t>(check.part)];
            j.truth = gt.name;
            j.pickable = gt.pickable;
            for (int n : gt.occluded_by_cells) j.covered_cells += n;
            j.has_error = gt.name == pick.part;
            if (j.has_error) {
                j.error_mm = check.error.translation_mm;
                j.error_deg = check.error.rotation_deg;
            }
        }
        judged.push_back(j);
    }
    return judged;
}

SceneScore scoreCycle(const CycleOutcome& outcome, const sim::GroundTruth& truth,
                      const EvaluationParams& params) {
    SceneScore s;
    s.seed = truth.seed;
    s.cycle_ok = outcome.ok;
    s.message = outcome.message;
    s.parts = static_cast<int>(truth.parts.size());
    for (const sim::PartTruth& p : truth.parts) s.pickable_parts += p.pickable ? 1 : 0;
    s.stage_ms = outcome.report.stage_ms;

    const std::vector<SegmentedCluster>& clusters = outcome.segmentation.clusters;
    const std::size_t n_parts = truth.parts.size();
    // Per cluster: which part it is (majority label, -1 none) and its part cells.
    std::vector<int> cluster_part(clusters.size(), -1);
    std::vector<std::map<int, int>> cluster_counts(clusters.size());
    std::vector<int> pieces(n_parts, 0), held(n_parts, 0);
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        // A fragment the matcher joined to a cluster is counted in that one.
        if (clusters[k].joined_into >= 0) {
            ++s.joined_fragments;
            continue;
        }
        s.reviewed += clusters[k].reviewed ? 1 : 0;
        cluster_counts[k] = partCounts(truth, clusters[k].cells);
        cluster_part[k] = majorityPart(truth, clusters[k].cells);
        for (const auto& [label, c] : cluster_counts[k]) held[static_cast<std::size_t>(label)] += c;
        if (cluster_part[k] >= 0) ++pieces[static_cast<std::size_t>(cluster_part[k])];
    }
    for (std::size_t p = 0; p < n_parts; ++p) s.over_segmented += pieces[p] >= 2 ? 1 : 0;

    std::vector<int> selected_pieces(n_parts, 0);
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        if (!clusters[k].selected || clusters[k].joined_into >= 0) continue;
        ++s.selected_clusters;
        const bool merged = isMerged(cluster_counts[k], params.merged_share);
        s.under_segmented += merged ? 1 : 0;
        const int part = cluster_part[k];
        if (part < 0) continue;
        const std::size_t p = static_cast<std::size_t>(part);
        if (!truth.parts[p].pickable) ++s.covered_selected;
        const bool whole = cluster_counts[k][part] >= params.found_share * held[p];
        if (whole && !merged)
            ++selected_pieces[p];
        else
            selected_pieces[p] += 2;  // a fragment or a merge: never "exactly one"
    }
    auto restOf = [&](std::size_t p) -> RestGroup& {
        return truth.parts[p].occludes.empty() ? s.on_plate : s.on_parts;
    };
    s.found.assign(n_parts, 0);
    for (std::size_t p = 0; p < n_parts; ++p) {
        s.found[p] = truth.parts[p].pickable && selected_pieces[p] == 1 && pieces[p] == 1;
        s.pickable_found += s.found[p];
        restOf(p).pickable += truth.parts[p].pickable ? 1 : 0;
        restOf(p).found += s.found[p];
    }

    // Identification of every matched (selected) cluster.
    for (std::size_t m = 0; m < outcome.matching.clusters.size(); ++m) {
        const ClusterMatch& cm = outcome.matching.clusters[m];
        const std::size_t k = static_cast<std::size_t>(outcome.selected[m]);
        if (clusters[k].joined_into >= 0) continue;  // a piece, counted in its part's cluster
        const int part = cluster_part[k];
        const bool right = cm.assigned && part >= 0 &&
                           truth.parts[static_cast<std::size_t>(part)].name == cm.pick.part;
        if (!cm.assigned)
            ++s.unassigned;
        else if (right)
            ++s.identified;
        else
            ++s.misidentified;
        if (part >= 0) {
            RestGroup& g = restOf(static_cast<std::size_t>(part));
            ++g.selected;
            g.identified += right ? 1 : 0;
        }
    }

    for (const JudgedPick& c : judgePicks(outcome, truth, params)) {
        if (++s.picks == 1) {
            s.first_pick_false = !c.false_reason.empty();
            s.first_pick_right = !s.first_pick_false;
        }
        if (c.has_error) {
            s.pose_error_mm.push_back(c.error_mm);
            s.pose_error_deg.push_back(c.error_deg);
        }
        if (!c.false_reason.empty()) s.false_picks.push_back(c);
    }
    return s;
}

Spread spread(std::vector<double> values) {
    Spread s;
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    // Nearest rank: the smallest value with at least 95 % of the values at or below it.
    const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n)));
    s.p95 = values[std::max<std::size_t>(rank, 1) - 1];
    s.max = values.back();
    return s;
}

nlohmann::json summaryJson(const std::vector<SceneScore>& scenes) {
    int pickable = 0, found = 0, selected = 0, covered = 0, identified = 0, misidentified = 0,
        unassigned = 0, over = 0, under = 0, picks = 0, failed = 0, joined = 0, reviewed = 0,
        first_right = 0, first_false = 0;
    RestGroup on_plate, on_parts;
    auto add = [](RestGroup& sum, const RestGroup& g) {
        sum.pickable += g.pickable, sum.found += g.found;
        sum.selected += g.selected, sum.identified += g.identified;
    };
    std::vector<double> err_mm, err_deg, cycle;
    std::map<std::string, std::vector<double>> stages;
    nlohmann::json false_list = nlohmann::json::array();
    nlohmann::json per_scene = nlohmann::json::array();
    for (const SceneScore& s : scenes) {
        pickable += s.pickable_parts;
        found += s.pickable_found;
        selected += s.selected_clusters;
        covered += s.covered_selected;
        identified += s.identified;
        misidentified += s.misidentified;
        unassigned += s.unassigned;
        over += s.over_segmented;
        under += s.under_segmented;
        joined += s.joined_fragments;
        reviewed += s.reviewed;
        picks += s.picks;
        add(on_plate, s.on_plate);
        add(on_parts, s.on_parts);
        first_right += s.first_pick_right ? 1 : 0;
        first_false += s.first_pick_false ? 1 : 0;
        failed += s.cycle_ok ? 0 : 1;
        err_mm.insert(err_mm.end(), s.pose_error_mm.begin(), s.pose_error_mm.end());
        err_deg.insert(err_deg.end(), s.pose_error_deg.begin(), s.pose_error_deg.end());
        cycle.push_back(s.cycle_ms);
        for (const auto& [stage, ms] : s.stage_ms) stages[stage].push_back(ms);
        for (const JudgedPick& f : s.false_picks) {
            false_list.push_back({{"seed", s.seed},
                                  {"pick", f.pick_id},
                                  {"picked_as", f.picked_as},
                                  {"truth", f.truth},
                                  {"reason", f.false_reason},
                                  {"truth_covered_cells", f.covered_cells},
                                  {"error_mm", f.error_mm},
                                  {"error_deg", f.error_deg}});
        }
        per_scene.push_back({{"seed", s.seed},
                             {"ok", s.cycle_ok},
                             {"parts", s.parts},
                             {"pickable", s.pickable_parts},
                             {"found", s.pickable_found},
                             {"selected", s.selected_clusters},
                             {"picks", s.picks},
                             {"false_picks", s.false_picks.size()}});
    }
    auto restJson = [](const RestGroup& g) {
        return nlohmann::json{{"pickable_parts", g.pickable},
                              {"pickable_found", g.found},
                              {"pickable_found_rate", ratio(g.found, g.pickable)},
                              {"selected_clusters", g.selected},
                              {"identified", g.identified},
                              {"identification_rate", ratio(g.identified, g.selected)}};
    };
    nlohmann::json stage_ms = nlohmann::json::object();
    for (const auto& [stage, v] : stages) stage_ms[stage] = spreadJson(spread(v), false);
    return {{"scenes", scenes.size()},
            {"failed_cycles", failed},
            {"pickable_parts", pickable},
            {"pickable_found", found},
            {"pickable_found_rate", ratio(found, pickable)},
            {"selected_clusters", selected},
            {"covered_selected", covered},
            {"over_segmented", over},
            {"under_segmented", under},
            {"joined_fragments", joined},
            {"reviewed_clusters", reviewed},
            {"identified", identified},
            {"misidentified", misidentified},
            {"identification_rate", ratio(identified, selected)},
            {"unassigned", unassigned},
            {"by_rest", {{"on_plate", restJson(on_plate)}, {"on_parts", restJson(on_parts)}}},
            {"picks", picks},
            {"false_picks", false_list.size()},
            {"false_pick_list", false_list},
            {"first_picks_right", first_right},
            {"first_picks_false", first_false},
            {"pose_error_mm", spreadJson(spread(err_mm), true)},
            {"pose_error_deg", spreadJson(spread(err_deg), true)},
            {"stage_ms", stage_ms},
            {"cycle_ms", spreadJson(spread(cycle), false)},
            {"per_scene", per_scene}};
}

std::string summaryTable(const std::vector<SceneScore>& scenes) {
    const nlohmann::json j = summaryJson(scenes);
    std::string out;
    char line[256];
    auto row = [&](const char* name, const std::string& value) {
        std::snprintf(line, sizeof line, "  %-34s %s\n", name, value.c_str());
        out += line;
    };
    auto num = [](double v, const char* fmt) {
        char b[64];
        std::snprintf(b, sizeof b, fmt, v);
        return std::string(b);
    };
    auto spreadText = [&](const nlohmann::json& s, const char* fmt) {
        std::string t = "median " + num(s["median"], fmt) + ", p95 " + num(s["p95"], fmt);
        if (s.contains("max")) t += ", max " + num(s["max"], fmt);
        return t;
    };
    out += "segmentation\n";
    row("pickable parts", std::to_string(j["pickable_parts"].get<int>()));
    row("found as exactly one cluster",
        std::to_string(j["pickable_found"].get<int>()) + " (" +
            num(100.0 * j["pickable_found_rate"].get<double>(), "%.1f") + " %)");
    row("selected clusters", std::to_string(j["selected_clusters"].get<int>()));
    row("selected clusters of covered parts", std::to_string(j["covered_selected"].get<int>()));
    row("over- / under-segmented", std::to_string(j["over_segmented"].get<int>()) + " / " +
                                       std::to_string(j["under_segmented"].get<int>()));
    row("fragments joined by the matcher", std::to_string(j["joined_fragments"].get<int>()));
    row("occluded, picked clear by matcher", std::to_string(j["reviewed_clusters"].get<int>()));
    out += "identification (selected clusters)\n";
    row("correct / wrong / unassigned", std::to_string(j["identified"].get<int>()) + " / " +
                                            std::to_string(j["misidentified"].get<int>()) + " / " +
                                            std::to_string(j["unassigned"].get<int>()));
    row("identification rate", num(100.0 * j["identification_rate"].get<double>(), "%.1f") + " %");
    out += "by how the part lies (on the plate / on other parts)\n";
    auto share = [&](const nlohmann::json& g, const char* n, const char* d, const char* rate) {
        return std::to_string(g[n].get<int>()) + " of " + std::to_string(g[d].get<int>()) + " (" +
               num(100.0 * g[rate].get<double>(), "%.1f") + " %)";
    };
    const nlohmann::json& plate = j["by_rest"]["on_plate"];
    const nlohmann::json& parts = j["by_rest"]["on_parts"];
    row("found", share(plate, "pickable_found", "pickable_parts", "pickable_found_rate") + " / " +
                     share(parts, "pickable_found", "pickable_parts", "pickable_found_rate"));
    row("identified", share(plate, "identified", "selected_clusters", "identification_rate") +
                          " / " +
                          share(parts, "identified", "selected_clusters", "identification_rate"));
    out += "pose (picks of correctly identified clusters)\n";
    row("translation error, mm", spreadText(j["pose_error_mm"], "%.3f"));
    row("rotation error, deg", spreadText(j["pose_error_deg"], "%.3f"));
    out += "safety\n";
    row("picks", std::to_string(j["picks"].get<int>()));
    row("FALSE PICKS", std::to_string(j["false_picks"].get<int>()));
    for (const nlohmann::json& f : j["false_pick_list"]) {
        std::snprintf(
            line, sizeof line, "    seed %llu pick %d: %s picked as %s (%s%s, %.3f mm, %.3f deg)\n",
            static_cast<unsigned long long>(f["seed"].get<uint64_t>()), f["pick"].get<int>(),
            f["truth"].get<std::string>().c_str(), f["picked_as"].get<std::string>().c_str(),
            f["reason"].get<std::string>().c_str(),
            f["reason"] == "covered part"
                ? (" by " + std::to_string(f["truth_covered_cells"].get<int>()) + " cells").c_str()
                : "",
            f["error_mm"].get<double>(), f["error_deg"].get<double>());
        out += line;
    }
    row("first picks right / false", std::to_string(j["first_picks_right"].get<int>()) + " / " +
                                         std::to_string(j["first_picks_false"].get<int>()) +
                                         " of " + std::to_string(j["scenes"].get<int>()) +
                                         " scans");
    out += "time\n";
    for (const auto& [stage, s] : j["stage_ms"].items()) {
        row((stage + ", ms").c_str(), spreadText(s, "%.1f"));
    }
    row("cycle, ms", spreadText(j["cycle_ms"], "%.1f"));
    if (j["failed_cycles"].get<int>() > 0) {
        row("FAILED CYCLES", std::to_string(j["failed_cycles"].get<int>()));
    }
    return out;
}

}  // namespace pickcell
