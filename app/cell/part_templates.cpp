#include "app/cell/part_templates.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/physics.h"
#include "sim/render.h"

namespace pickcell {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

struct Face {
    Eigen::Vector3d up_in_part;  // world z seen from the part frame
    std::vector<Eigen::Isometry3d> poses;
};

// The rotations of the part frame that leave the part unchanged: the
// discrete group, each element also turned about every continuous axis in
// steps of one degree (finer than any face tolerance). For the library's
// parts (a continuous axis has at most a flip beside it) that is the whole
// group.
std::vector<Eigen::Matrix3d> symmetryRotations(const std::vector<sim::Symmetry>& symmetries) {
    std::vector<Eigen::Matrix3d> group = sim::discreteSymmetryGroup(symmetries);
    for (const sim::Symmetry& s : symmetries) {
        if (s.kind != sim::Symmetry::Kind::kContinuous) continue;
        std::vector<Eigen::Matrix3d> turned;
        for (const Eigen::Matrix3d& g : group) {
            for (int k = 0; k < 360; ++k)
                turned.push_back(
                    g *
                    Eigen::AngleAxisd(2 * M_PI * k / 360, s.axis.normalized()).toRotationMatrix());
        }
        group = std::move(turned);
    }
    return group;
}

// Two rests are one face when a symmetry of the part maps one "up" direction
// (in the part frame) within `tolerance_deg` of the other: a knob lying on
// its side rolled by any angle shows the same surface, and so does a box
// turned upside down. Without it the drops of one face split into several
// and crowd a real face out of the most frequent ones.
bool sameFace(const Eigen::Vector3d& up_a, const Eigen::Vector3d& up_b,
              const std::vector<Eigen::Matrix3d>& symmetry, double tolerance_deg) {
    const double min_cos = std::cos(tolerance_deg * kDegToRad);
    return std::any_of(symmetry.begin(), symmetry.end(),
                       [&](const Eigen::Matrix3d& g) { return (g * up_a).dot(up_b) > min_cos; });
}

// The rest pose turned about the vertical through the part origin by
// k 360 / (n m) degrees, k = 0 .. n - 1, where m is the order of the part's
// vertical symmetry at rest and n = ceil(yaws / m): the turns span one
// symmetry sector. One pose if the symmetry is continuous.
std::vector<Eigen::Isometry3d> yawVariants(const Eigen::Isometry3d& rest,
                                           const std::vector<sim::Symmetry>& symmetries, int yaws) {
    const Symmetry s = templateSymmetry(symmetries, rest);
    if (s.kind == Symmetry::Kind::kContinuous || yaws <= 1) return {rest};
    const int order = s.kind == Symmetry::Kind::kCyclic ? std::max(1, s.order) : 1;
    const int n = std::max(1, (yaws + order - 1) / order);
    std::vector<Eigen::Isometry3d> out;
    for (int k = 0; k < n; ++k) {
        Eigen::Isometry3d T = rest;
        T.linear() =
            Eigen::AngleAxisd(2 * M_PI * k / (n * order), Eigen::Vector3d::UnitZ()) * rest.linear();
        out.push_back(T);
    }
    return out;
}

// The template of `part` resting alone at `rest`: scanned by the simulated
// sensor and segmented with the cell's parameters. False (and `error`) if the
// render fails or gives no cluster.
bool scanRest(const sim::PartModel& part, const sim::PartLibrary& library,
              const Eigen::Isometry3d& rest, const sim::SensorParams& sensor,
              const PlateModel& plate, const SegmentationParams& seg, uint64_t seed,
              PartTemplate& pt, std::string& error) {
    sim::Scene scene;
    scene.parts.push_back({part.name, rest});
    const sim::RenderResult scan = sim::render(scene, library, sensor, seed + 104729);
    if (!scan.ok) {
        error = "render of part '" + part.name + "' failed: " + scan.message;
        return false;
    }
    const RangeMap map = toRangeMap(scan.recording);
    const SegmentationResult s = segment(map, plate, seg);
    // The part is alone: every cluster is the part. A part with steps (a T
    // upside down, a standing bracket) falls apart into several clusters at
    // its walls; the template must be all of them, or the matcher would
    // mistake a fragment for the whole and could not see what lies over the
    // rest (matching/cover_check.h).
    CellIndices cells;
    for (const SegmentedCluster& c : s.clusters) {
        cells.insert(cells.end(), c.cells.begin(), c.cells.end());
    }
    std::sort(cells.begin(), cells.end());
    if (!s.ok || cells.empty()) {
        error = "part '" + part.name + "' gave no cluster on one face: " + s.message;
        return false;
    }
    pt.entry.tmpl.part = part.name;
    pt.entry.tmpl.T_template_model = rest;
    pt.entry.tmpl.map = cutCluster(map, cells);
    // From the model, what the scan cannot give: the whole silhouette.
    pt.entry.tmpl.silhouette = sim::topSilhouette(part, rest, map);
    // And the rest of its surface, two cells apart: the matcher closes the
    // gaps between the samples (matching/cover_check.h, outlineTop), and a
    // denser sampling would make the template files four times larger.
    const double cell_mm =
        std::min(std::abs(map.grid.x_spacing_mm), std::abs(map.grid.y_spacing_mm));
    pt.entry.tmpl.body =
        sim::surfaceUnderTop(part, rest, map, pt.entry.tmpl.silhouette, 2.0 * cell_mm);
    pt.entry.tmpl.symmetry = templateSymmetry(part.symmetries, rest);
    pt.entry.source = "model '" + part.name + "' via the simulated sensor";
    return true;
}

}  // namespace

RangeMap cutCluster(const RangeMap& map, const CellIndices& cells) {
    const CellBox box = boundingBox(map, cells);
    RangeMap cut(box.row_max - box.row_min + 1, box.col_max - box.col_min + 1);
    for (CellIndex i : cells)
        cut.at(map.rowOf(i) - box.row_min, map.colOf(i) - box.col_min) = map[i];
    for (int r = 0; r < cut.rows(); ++r) cut.row_info[r] = map.row_info[box.row_min + r];
    cut.grid = map.grid;
    cut.grid.x_origin_mm += box.col_min * map.grid.x_spacing_mm;
    cut.grid.y_origin_mm = cut.row_info.empty() ? 0.0 : cut.row_info.front().y_mm;
    return cut;
}

Symmetry templateSymmetry(const std::vector<sim::Symmetry>& part_symmetries,
                          const Eigen::Isometry3d& T_world_part_rest) {
    Symmetry best;  // none
    for (const sim::Symmetry& s : part_symmetries) {
        const Eigen::Vector3d axis = T_world_part_rest.linear() * s.axis;
        if (std::abs(axis.z()) < std::cos(25.0 * kDegToRad)) continue;  // not vertical at rest
        Symmetry t;
        t.axis = axis.z() > 0 ? axis : -axis;
        t.point = T_world_part_rest.translation();
        if (s.kind == sim::Symmetry::Kind::kContinuous) {
            t.kind = Symmetry::Kind::kContinuous;
            return t;
        }
        t.kind = Symmetry::Kind::kCyclic;
        t.order = s.order;
        if (best.kind == Symmetry::Kind::kNone || t.order > best.order) best = t;
    }
    return best;
}

PlateFit simulatedPlate(const sim::SensorParams& sensor, const PlateParams& params, uint64_t seed) {
    const sim::RenderResult empty =
        sim::render(sim::Scene{}, sim::PartLibrary::standard(), sensor, seed);
    if (!empty.ok) {
        PlateFit fit;
        fit.message = "empty-plate render failed: " + empty.message;
        return fit;
    }
    return fitPlate(toRangeMap(empty.recording), params);
}

PartTemplatesResult partTemplates(const sim::PartModel& part, const sim::SensorParams& sensor,
                                  const PlateModel& plate, const SegmentationParams& seg,
                                  const FaceSearchParams& params, uint64_t seed) {
    PartTemplatesResult out;
    sim::PartLibrary library;
    library.add(part);
    sim::DropParams drop;
    drop.parts = 1;
    drop.placement = "separated";
    drop.region_x_mm = drop.region_y_mm = 20.0;  // near the centre of the field

    // 1. Resting faces: where world "up" points in the part frame after a drop.
    std::vector<Face> faces;
    const std::vector<Eigen::Matrix3d> symmetry = symmetryRotations(part.symmetries);
    for (int k = 0; k < params.drops; ++k) {
        const sim::SceneResult s = sim::generateScene(library, drop, seed + 7919 * k, {part.name});
        if (!s.settled || s.scene.parts.size() != 1) continue;
        const Eigen::Isometry3d& T = s.scene.parts.front().T_world_part;
        const Eigen::Vector3d up = T.linear().transpose() * Eigen::Vector3d::UnitZ();
        auto same = std::find_if(faces.begin(), faces.end(), [&](const Face& f) {
            return sameFace(f.up_in_part, up, symmetry, params.same_face_deg);
        });
        if (same == faces.end()) {
            faces.push_back({up, {T}});
        } else {
            same->poses.push_back(T);
        }
    }
    if (faces.empty()) {
        out.message = "part '" + part.name + "' never came to rest on the plate";
        return out;
    }
    std::stable_sort(faces.begin(), faces.end(),
                     [](const Face& a, const Face& b) { return a.poses.size() > b.poses.size(); });

    // 2. One scan per face and yaw; its clusters are the template.
    auto rolls = [&](const Face& f) {
        return std::any_of(part.symmetries.begin(), part.symmetries.end(),
                           [&](const sim::Symmetry& s) {
                               return s.kind == sim::Symmetry::Kind::kContinuous &&
                                      std::abs(s.axis.normalized().dot(f.up_in_part.normalized())) <
                                          std::sin(params.same_face_deg * kDegToRad);
                           });
    };
    int faces_kept = 0;
    for (const Face& f : faces) {
        if (faces_kept >= params.max_faces) break;
        const double share = static_cast<double>(f.poses.size()) / params.drops;
        if (share < params.min_face_share) break;
        if (rolls(f) && share < params.min_rolling_face_share) continue;
        ++faces_kept;
        for (const Eigen::Isometry3d& rest :
             yawVariants(f.poses.front(), part.symmetries, params.yaws_per_face)) {
            PartTemplate pt;
            if (!scanRest(part, library, rest, sensor, plate, seg, seed, pt, out.message))
                return out;
            pt.drops_on_face = static_cast<int>(f.poses.size());
            pt.entry.face = "face-" + std::to_string(faces_kept) + " (" +
                            std::to_string(f.poses.size()) + "/" + std::to_string(params.drops) +
                            " drops)";
            out.templates.push_back(std::move(pt));
        }
    }
    out.ok = true;
    out.message = std::to_string(faces_kept) + " faces (" + std::to_string(out.templates.size()) +
                  " templates) of '" + part.name + "' from " + std::to_string(params.drops) +
                  " drops";
    return out;
}

TemplateDatabase simulatorTemplates(const std::string& dir, const sim::PartLibrary& library,
                                    const sim::SensorParams& sensor, const PlateModel& plate,
                                    const SegmentationParams& seg, uint64_t seed) {
    TemplateDatabase db = TemplateDatabase::openOrCreate(dir);
    if (!db.entries().empty()) return db;
    for (const std::string& name : library.names()) {
        const PartTemplatesResult r =
            partTemplates(library.at(name), sensor, plate, seg, FaceSearchParams{}, seed);
        if (!r.ok) throw Error("templates of '" + name + "': " + r.message);
        for (const PartTemplate& t : r.templates) db.add(t.entry);
        spdlog::debug("{}", r.message);
    }
    // What was stored, so a fresh database and a loaded one give the same
    // results bit for bit (the stored model poses are rounded).
    return TemplateDatabase::open(dir);
}

}  // namespace pickcell
