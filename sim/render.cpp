#include "sim/render.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "core/params.h"
#include "sim/random.h"
#include "sim/raytracer.h"

namespace pickcell::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kLift = 2e-3f;  // mm: secondary rays start this far off the surface

// What each random draw is for: one independent stream per purpose.
enum Purpose : uint64_t {
    kNoiseA = 1,
    kNoiseB,
    kMixedDraw,
    kMixedWeight,
    kOutlierDraw,
    kOutlierValue,
    kTexture,
};

// Box-Muller: z = sqrt(-2 ln u1) cos(2 pi u2) is N(0, 1).
double gaussian(uint64_t seed, int row, int col) {
    const double u1 = 1.0 - uniform(seed, row, col, kNoiseA);  // (0, 1]
    const double u2 = uniform(seed, row, col, kNoiseB);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

// The plate's texture: two plane waves of random direction and phase (drawn
// from the seed), periods P and 0.61 P, peak amplitude A.
struct PlateTexture {
    double amplitude = 0, kx[2] = {0, 0}, ky[2] = {0, 0}, phase[2] = {0, 0};
    PlateTexture(const SensorParams& p, uint64_t seed) : amplitude(p.plate_texture_mm / 2) {
        for (int i = 0; i < 2; ++i) {
            const double a = 2 * kPi * uniform(seed, -1, i, kTexture);
            const double k = 2 * kPi / (p.plate_texture_period_mm * (i ? 0.61 : 1.0));
            kx[i] = k * std::cos(a);
            ky[i] = k * std::sin(a);
            phase[i] = 2 * kPi * uniform(seed, -2, i, kTexture);
        }
    }
    double at(double x, double y) const {
        if (amplitude == 0) return 0;
        return amplitude * (std::sin(kx[0] * x + ky[0] * y + phase[0]) +
                            std::sin(kx[1] * x + ky[1] * y + phase[1]));
    }
};

// Up to kPacketSize neighbouring cells of one profile: the top surface at
// each and whether the sensor reports it.
struct Samples {
    int mesh[kPacketSize];       // mesh of the top surface, -1 if the vertical ray meets nothing
    float z[kPacketSize];        // z of the top surface (valid where mesh >= 0)
    bool measured[kPacketSize];  // lit by the laser and seen by the camera
};

// Which meshes a ray sees: Embree's geometry mask (the ray sees a mesh iff
// ray mask & mesh mask != 0), refined by a filter on the ray id where masks
// alone cannot tell parts apart.
struct Visibility {
    unsigned mask = ~0u;
    RayFilter filter = RayFilter::kNone;
    unsigned id = 0;
};

// Part k's mask bit: bits 0-30 are shared out to the parts modulo 31, bit 31
// is the plate's. With up to 31 parts each part has a bit of its own and
// masks alone select or exclude a part, with no per-hit filter call.
constexpr int kPartBits = 31;
unsigned partMask(int k) { return 1u << (k % kPartBits); }
constexpr unsigned kPlateMask = 1u << kPartBits;

void setRay(RTCRay16& r, int i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_far,
            const Visibility& v) {
    r.org_x[i] = o.x();
    r.org_y[i] = o.y();
    r.org_z[i] = o.z();
    r.dir_x[i] = d.x();
    r.dir_y[i] = d.y();
    r.dir_z[i] = d.z();
    r.tnear[i] = 0.0f;
    r.tfar[i] = t_far;
    r.time[i] = 0.0f;
    r.mask[i] = v.mask;
    r.id[i] = v.id;
    r.flags[i] = 0;
}

bool any(const int* valid) {
    for (int i = 0; i < kPacketSize; ++i) {
        if (valid[i]) return true;
    }
    return false;
}

class Sensor {
  public:
    Sensor(const SensorParams& p, float z_top) : p_(p), z_top_(z_top) {
        const double th = p.triangulation_angle_deg * kPi / 180.0;
        to_camera_ = Eigen::Vector3f(0.0f, float(std::sin(th)), float(std::cos(th)));
    }

    // The cells (x[i], y) for lanes with active[i], as three packets: the
    // vertical rays from z_top down, then for the lanes that hit, the laser
    // rays, then for the lanes that are lit, the camera rays; all seeing only
    // what `v` lets them. Each lane does the arithmetic of a single ray: the
    // first hit p = (x, y, z_top - t) with the unit normal n facing up the
    // ray; secondary rays start at p + lift n. Lit: n faces the fan origin L
    // and the segment to L is free. Seen: n faces the camera and the ray
    // towards it is free.
    void sample(const RayScene& scene, const float* x, float y, const bool* active,
                const Visibility& v, Samples& s) const {
        alignas(64) int valid[kPacketSize];
        RTCRayHit16 down;
        const Eigen::Vector3f dir_down(0, 0, -1);
        for (int i = 0; i < kPacketSize; ++i) {
            s.mesh[i] = -1;
            s.measured[i] = false;
            valid[i] = active[i] ? -1 : 0;
            if (!active[i]) continue;
            setRay(down.ray, i, {x[i], y, z_top_}, dir_down, kInf, v);
            down.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            down.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        if (!any(valid)) return;
        scene.intersect16(valid, down, v.filter);

        Eigen::Vector3f origin[kPacketSize], normal[kPacketSize];
        alignas(64) int lit[kPacketSize];
        RTCRay16 laser;
        for (int i = 0; i < kPacketSize; ++i) {
            lit[i] = 0;
            if (!valid[i] || down.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
            s.mesh[i] = static_cast<int>(down.hit.geomID[i]);
            s.z[i] = z_top_ - down.ray.tfar[i];
            Eigen::Vector3f n(down.hit.Ng_x[i], down.hit.Ng_y[i], down.hit.Ng_z[i]);
            n.normalize();
            if (n.dot(dir_down) > 0) n = -n;
            normal[i] = n;
            origin[i] = Eigen::Vector3f(x[i], y, s.z[i]) + kLift * n;
            Eigen::Vector3f to_laser =
                Eigen::Vector3f(float(p_.laser_x_mm), y, float(p_.laser_height_mm)) - origin[i];
            const float d = to_laser.norm();
            to_laser /= d;
            if (n.dot(to_laser) <= 0) continue;
            setRay(laser, i, origin[i], to_laser, d, v);
            lit[i] = -1;
        }
        if (!any(lit)) return;
        scene.occluded16(lit, laser, v.filter);

        alignas(64) int look[kPacketSize];
        RTCRay16 camera;
        for (int i = 0; i < kPacketSize; ++i) {
            look[i] = 0;
            // Embree sets tfar = -inf on an occluded ray.
            if (!lit[i] || laser.tfar[i] < 0.0f || normal[i].dot(to_camera_) <= 0) continue;
            setRay(camera, i, origin[i], to_camera_, kInf, v);
            look[i] = -1;
        }
        if (!any(look)) return;
        scene.occluded16(look, camera, v.filter);
        for (int i = 0; i < kPacketSize; ++i) s.measured[i] = look[i] && camera.tfar[i] >= 0.0f;
    }

    // For each lane whose top surface is a part (mesh in [0, n_parts)), the
    // part a vertical ray from that surface point meets first from outside,
    // or -1 if it meets the plate or nothing. Ignoring the upper part's own
    // triangles keeps faces that touch it exactly (a part lying on another)
    // from being skipped: by its mask bit when it has one of its own, else by
    // a filter.
    // The ray looks for that part from max_sink_mm above where it leaves the
    // upper part's solid: a part met higher up is inside the solid, where the
    // meshes interpenetrate (the rigid-body shapes are coarser than the
    // rendered meshes: a washer's rim pokes 0.1 mm into the box edge it leans
    // on, a blob's flank into its neighbour's), which says nothing of one
    // lying on the other; a resting part sinks at most about that far into
    // what it lies on.
    // A face the ray leaves a part through is no part under it: the ray
    // started inside that part, where two neighbours side by side
    // interpenetrate (two discs on the plate whose rims overlap by a sliver:
    // each one's top is over the other's solid there, and the other's
    // underside below). The ray goes on from such a face. Whether a face is
    // met from outside follows from its geometric normal against that of the
    // face the ray left the upper part through (the meshes are closed and
    // wound outwards, sim/mesh.h, so the two signs differ on entering).
    void partsBelow(const RayScene& scene, const float* x, float y, const Samples& s, int n_parts,
                    int* below) const {
        const bool own_bits = n_parts <= kPartBits;
        alignas(64) int valid[kPacketSize];
        RTCRayHit16 own, down;
        for (int i = 0; i < kPacketSize; ++i) {
            below[i] = -1;
            valid[i] = s.mesh[i] >= 0 && s.mesh[i] < n_parts ? -1 : 0;
            if (!valid[i]) continue;
            Visibility v;  // first: the upper part alone, past its top
            v.mask = own_bits ? partMask(s.mesh[i]) : ~0u;
            v.id = static_cast<unsigned>(s.mesh[i]);
            setRay(own.ray, i, {x[i], y, s.z[i]}, {0, 0, -1}, kInf, v);
            own.ray.tnear[i] = kLift;
            own.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            own.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        if (!any(valid)) return;
        scene.intersect16(valid, own, own_bits ? RayFilter::kNone : RayFilter::kOnlyId);
        for (int i = 0; i < kPacketSize; ++i) {
            if (!valid[i]) continue;
            Visibility v;  // then every other part, from max_sink_mm above where it left
            v.mask = own_bits ? ~partMask(s.mesh[i]) : ~0u;
            v.id = static_cast<unsigned>(s.mesh[i]);
            setRay(down.ray, i, {x[i], y, s.z[i]}, {0, 0, -1}, kInf, v);
            if (own.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID)
                down.ray.tnear[i] = std::max(0.0f, own.ray.tfar[i] - float(p_.max_sink_mm));
        }
        // A ray passes through at most a few parts it started inside.
        constexpr int kMaxExits = 4;
        for (int round = 0; round <= kMaxExits && any(valid); ++round) {
            for (int i = 0; i < kPacketSize; ++i) {
                down.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                down.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            }
            scene.intersect16(valid, down, own_bits ? RayFilter::kNone : RayFilter::kExcludeId);
            for (int i = 0; i < kPacketSize; ++i) {
                if (!valid[i]) continue;
                const unsigned g = down.hit.geomID[i];
                if (g == RTC_INVALID_GEOMETRY_ID || static_cast<int>(g) >= n_parts) {
                    valid[i] = 0;  // the plate or nothing
                    continue;
                }
                const bool left = own.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID &&
                                  down.hit.Ng_z[i] * own.hit.Ng_z[i] > 0.0f;
                if (!left || round == kMaxExits) {
                    below[i] = left ? -1 : static_cast<int>(g);
                    valid[i] = 0;
                    continue;
                }
                down.ray.tnear[i] = down.ray.tfar[i] + kLift;  // on past the face it left by
                down.ray.tfar[i] = kInf;
            }
        }
    }

  private:
    SensorParams p_;
    float z_top_;
    Eigen::Vector3f to_camera_;
};

// One Embree device for the process: creating one costs tens of ms (thread
// and ISA set-up), and a device is thread-safe.
std::shared_ptr<RayDevice> sharedDevice() {
    static const std::shared_ptr<RayDevice> device = std::make_shared<RayDevice>();
    return device;
}

struct RowSpan {
    int first = 0, last = -1;  // inclusive
};

// Rows whose stage position lies in [y0, y1]; y is increasing.
RowSpan rowsCovering(const std::vector<double>& y, double y0, double y1) {
    RowSpan s;
    s.first = static_cast<int>(std::lower_bound(y.begin(), y.end(), y0) - y.begin());
    s.last = static_cast<int>(std::upper_bound(y.begin(), y.end(), y1) - y.begin()) - 1;
    return s;
}

}  // namespace

RenderResult render(const Scene& scene, const PartLibrary& library, const SensorParams& p,
                    uint64_t seed) {
    RenderResult out;
    std::string error;
    if (!isValid(p, &error)) {
        out.message = "invalid sensor parameters: " + error;
        return out;
    }
    const int n_parts = static_cast<int>(scene.parts.size());
    std::vector<Mesh> meshes;
    for (const ScenePart& part : scene.parts) {
        if (!library.contains(part.name)) {
            out.message = "scene holds part '" + part.name + "', which the library does not";
            return out;
        }
        meshes.push_back(transformed(library.at(part.name).mesh, part.T_world_part));
    }
    meshes.push_back(plateMesh(scene.plate));
    std::vector<const Mesh*> all;
    Eigen::AlignedBox3f box;
    for (const Mesh& m : meshes) {
        all.push_back(&m);
        box.extend(bounds(m));
    }
    // Geometry masks give each part its own bit when there are at most 31
    // (Sensor), so the alone and below rays need no filter; beyond that the
    // scene allows filters.
    std::vector<unsigned> masks;
    for (int k = 0; k < n_parts; ++k) masks.push_back(partMask(k));
    masks.push_back(kPlateMask);
    const RayScene rays(sharedDevice(), all, masks, n_parts > kPartBits);
    const Sensor sensor(p, box.max().z() + 10.0f);
    const StageTrack track = stageTrack(p);
    const PlateTexture texture(p, seed);
    const int rows = p.profiles, cols = p.columns;
    const std::size_t cells = static_cast<std::size_t>(rows) * cols;
    auto xOf = [&](int c) { return float(p.x_origin_mm + p.x_spacing_mm * c); };

    // Pass 1: the ideal height of every cell, its label, and the over-relations
    // counted per (upper, lower) pair. Rows are independent; a thread's
    // counts are integers, so their sum does not depend on the schedule.
    std::vector<float> ideal(cells, kNaN);
    std::vector<int16_t> labels(cells, static_cast<int16_t>(kLabelMissing));
    const std::size_t n_pairs = static_cast<std::size_t>(n_parts) * n_parts;
    tbb::enumerable_thread_specific<std::vector<int>> over_local(
        [n_pairs] { return std::vector<int>(n_pairs, 0); });
    tbb::parallel_for(
        tbb::blocked_range<int>(0, rows, 4), [&](const tbb::blocked_range<int>& range) {
            std::vector<int>& over = over_local.local();
            float x[kPacketSize];
            bool active[kPacketSize];
            int below[kPacketSize];
            Samples s;
            for (int r = range.begin(); r < range.end(); ++r) {
                const float y = float(track.y_mm[r]);
                for (int c0 = 0; c0 < cols; c0 += kPacketSize) {
                    for (int i = 0; i < kPacketSize; ++i) {
                        active[i] = c0 + i < cols;
                        x[i] = xOf(c0 + i);
                    }
                    sensor.sample(rays, x, y, active, Visibility{}, s);
                    sensor.partsBelow(rays, x, y, s, n_parts, below);
                    for (int i = 0; i < kPacketSize; ++i) {
                        if (s.mesh[i] < 0) continue;
                        const bool is_part = s.mesh[i] < n_parts;
                        if (below[i] >= 0)
                            ++over[static_cast<std::size_t>(s.mesh[i]) * n_parts + below[i]];
                        if (!s.measured[i]) continue;
                        const std::size_t k = static_cast<std::size_t>(r) * cols + c0 + i;
                        ideal[k] = s.z[i];
                        if (!is_part) ideal[k] += float(texture.at(x[i], y));
                        labels[k] = static_cast<int16_t>(is_part ? s.mesh[i] : kLabelPlate);
                    }
                }
            }
        });
    std::vector<int> over(n_pairs, 0);
    for (const std::vector<int>& local : over_local) {
        for (std::size_t i = 0; i < n_pairs; ++i) over[i] += local[i];
    }

    // Alone: each part under the same sensor over its bounding-box footprint
    // with nothing else in the scene. Its rays see part k only: by its mask
    // bit, and, when parts share bits, by a filter on the ray id too. A cell
    // whose reported surface is part k counts without tracing: its vertical
    // ray meets k first and its laser and camera rays are free of everything,
    // so of k too. Tasks are (part, tile of rows); counts are per task and
    // summed in order.
    struct AloneTask {
        int part, r0, r1, c0, c1;  // rows [r0, r1), columns [c0, c1]
    };
    std::vector<AloneTask> tasks;
    constexpr int kAloneTileRows = 8;
    for (int k = 0; k < n_parts; ++k) {
        const Eigen::AlignedBox3f b = bounds(meshes[k]);
        const RowSpan span = rowsCovering(track.y_mm, b.min().y(), b.max().y());
        const int c0 = std::max(0, int(std::floor((b.min().x() - p.x_origin_mm) / p.x_spacing_mm)));
        const int c1 =
            std::min(cols - 1, int(std::ceil((b.max().x() - p.x_origin_mm) / p.x_spacing_mm)));
        for (int r = span.first; r <= span.last; r += kAloneTileRows) {
            tasks.push_back({k, r, std::min(span.last + 1, r + kAloneTileRows), c0, c1});
        }
    }
    std::vector<int> task_cells(tasks.size(), 0);
    tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t t) {
        const AloneTask& task = tasks[t];
        Visibility v;
        v.mask = partMask(task.part);
        v.filter = n_parts > kPartBits ? RayFilter::kOnlyId : RayFilter::kNone;
        v.id = static_cast<unsigned>(task.part);
        float x[kPacketSize];
        bool active[kPacketSize];
        Samples s;
        int n = 0;
        for (int r = task.r0; r < task.r1; ++r) {
            const float y = float(track.y_mm[r]);
            for (int c0 = task.c0; c0 <= task.c1; c0 += kPacketSize) {
                for (int i = 0; i < kPacketSize; ++i) {
                    const int c = c0 + i;
                    x[i] = xOf(c);
                    const bool in = c <= task.c1;
                    const bool seen =
                        in && labels[static_cast<std::size_t>(r) * cols + c] == task.part;
                    n += seen;
                    active[i] = in && !seen;
                }
                sensor.sample(rays, x, y, active, v, s);
                for (int i = 0; i < kPacketSize; ++i) n += s.measured[i];
            }
        }
        task_cells[t] = n;
    });

    // Pass 2: imperfections and the 16-bit coding; reads `ideal` only, so
    // neighbours see unperturbed values and the result is order-free.
    pickcell::Recording rec = emptyRecording(p);
    rec.raw.assign(cells, 0);
    const double z_lo = p.z_offset_mm, z_hi = std::min(p.z_max_mm, z_lo + 65535 * p.z_scale_mm);
    tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
        for (int r = range.begin(); r < range.end(); ++r) {
            for (int c = 0; c < cols; ++c) {
                const std::size_t i = static_cast<std::size_t>(r) * cols + c;
                double z = ideal[i];
                if (!std::isnan(z) && p.mixed_probability > 0 &&
                    uniform(seed, r, c, kMixedDraw) < p.mixed_probability) {
                    // A cell on a height step: the laser line straddles both
                    // surfaces and the peak lands between them.
                    double step = 0.0;
                    const int nb[4][2] = {{r, c - 1}, {r, c + 1}, {r - 1, c}, {r + 1, c}};
                    for (const auto& q : nb) {
                        if (q[0] < 0 || q[0] >= rows || q[1] < 0 || q[1] >= cols) continue;
                        const float zn = ideal[static_cast<std::size_t>(q[0]) * cols + q[1]];
                        if (!std::isnan(zn) && std::abs(zn - z) > std::abs(step)) step = zn - z;
                    }
                    if (std::abs(step) > p.mixed_jump_mm) {
                        z += (0.15 + 0.7 * uniform(seed, r, c, kMixedWeight)) * step;
                    }
                }
                if (!std::isnan(z) && p.noise_sigma_mm > 0)
                    z += p.noise_sigma_mm * gaussian(seed, r, c);
                if (p.outlier_probability > 0 &&
                    uniform(seed, r, c, kOutlierDraw) < p.outlier_probability) {
                    z = z_lo + (z_hi - z_lo) * uniform(seed, r, c, kOutlierValue);
                    labels[i] = static_cast<int16_t>(kLabelOutlier);
                }
                if (std::isnan(z)) continue;
                const double v = std::round((z - z_lo) / p.z_scale_mm);
                if (v < 1 || v > 65535 || z > p.z_max_mm) {
                    labels[i] = static_cast<int16_t>(kLabelMissing);
                    continue;
                }
                rec.raw[i] = static_cast<uint16_t>(v);
            }
        }
    });
    rec.row_info.resize(rows);
    for (int r = 0; r < rows; ++r) {
        rec.row_info[r].y_mm = track.y_mm[r] + p.y_origin_offset_mm;
        rec.row_info[r].timestamp_s = track.t_s[r];
        rec.row_info[r].encoder = std::llround(track.y_mm[r] / p.encoder_mm_per_tick);
    }

    // Ground truth: visibility against each part rendered alone, and the
    // over-relations.
    GroundTruth& truth = out.truth;
    truth.rows = rows;
    truth.cols = cols;
    truth.seed = seed;
    truth.y_origin_offset_mm = p.y_origin_offset_mm;
    truth.parts.resize(n_parts);
    for (std::size_t t = 0; t < tasks.size(); ++t) {
        truth.parts[tasks[t].part].alone_cells += task_cells[t];
    }
    for (std::size_t i = 0; i < cells; ++i) {
        if (labels[i] >= 0) ++truth.parts[labels[i]].visible_cells;
    }
    for (int k = 0; k < n_parts; ++k) {
        PartTruth& t = truth.parts[k];
        t.id = k;
        t.name = scene.parts[k].name;
        t.T_world_part = scene.parts[k].T_world_part;
        t.symmetries = library.at(t.name).symmetries;
        for (int j = 0; j < n_parts; ++j) {
            if (j == k) continue;
            if (over[static_cast<std::size_t>(k) * n_parts + j] >= p.min_overlap_cells) {
                t.occludes.push_back(j);
            }
            const int over_k = over[static_cast<std::size_t>(j) * n_parts + k];
            if (over_k >= p.min_overlap_cells) {
                t.occluded_by.push_back(j);
                t.occluded_by_cells.push_back(over_k);
            }
        }
        t.visible_fraction = t.alone_cells > 0 ? double(t.visible_cells) / t.alone_cells : 0.0;
        t.pickable = t.occluded_by.empty() && t.visible_cells > 0;
    }
    truth.labels = std::move(labels);
    out.recording = std::move(rec);
    out.ok = true;
    out.message = "rendered " + std::to_string(rows) + " profiles of " + std::to_string(cols) +
                  " columns, " + std::to_string(n_parts) + " parts";
    return out;
}

std::vector<Eigen::Vector3f> topSilhouette(const PartModel& part,
                                           const Eigen::Isometry3d& T_world_part,
                                           const pickcell::RangeMap& grid) {
    std::vector<Eigen::Vector3f> out;
    const GridSpec& g = grid.grid;
    if (grid.empty() || g.x_spacing_mm == 0.0 || grid.row_info.size() != std::size_t(grid.rows()))
        return out;
    const Mesh mesh = transformed(part.mesh, T_world_part);
    if (mesh.vertices.empty()) return out;
    Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
    for (const Eigen::Vector3f& v : mesh.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    // Columns under the part's x extent; rows whose y lies in its y extent.
    const double c_a = (lo.x() - g.x_origin_mm) / g.x_spacing_mm;
    const double c_b = (hi.x() - g.x_origin_mm) / g.x_spacing_mm;
    const int c0 = std::max(0, int(std::floor(std::min(c_a, c_b))) - 1);
    const int c1 = std::min(grid.cols() - 1, int(std::ceil(std::max(c_a, c_b))) + 1);
    const RayScene rays(sharedDevice(), {&mesh}, {}, false);
    const float z_above = hi.z() + 10.0f, depth = hi.z() - lo.z() + 20.0f;
    std::vector<std::vector<Eigen::Vector3f>> per_row(static_cast<std::size_t>(grid.rows()));
    tbb::parallel_for(0, grid.rows(), [&](int r) {
        const float y = float(grid.row_info[static_cast<std::size_t>(r)].y_mm);
        if (y < lo.y() - 1.0f || y > hi.y() + 1.0f) return;
        for (int c = c0; c <= c1; ++c) {
            const float x = float(g.x_origin_mm + c * g.x_spacing_mm);
            const Hit h = rays.intersect({x, y, z_above}, {0, 0, -1}, 0.0f, depth);
            if (h.hit) per_row[static_cast<std::size_t>(r)].emplace_back(x, y, z_above - h.t);
        }
    });
    for (const auto& row : per_row) out.insert(out.end(), row.begin(), row.end());
    return out;
}

namespace {

// Points of a triangle at most s apart: lines parallel to its longest edge,
// s apart, each sampled at most s apart (so a sliver gets few points).
template <class Emit>
void sampleTriangle(Eigen::Vector3f a, Eigen::Vector3f b, Eigen::Vector3f c, float s, Emit emit) {
    // a-b the longest edge, c the apex.
    if ((c - a).norm() > (b - a).norm()) std::swap(b, c);
    if ((c - b).norm() > (b - a).norm()) std::swap(a, c);
    const Eigen::Vector3f base = b - a;
    const float L = base.norm();
    if (L <= 0.0f) return emit(a);
    const float height = ((c - a) - base * ((c - a).dot(base) / (L * L))).norm();
    const int lines = std::max(1, int(std::ceil(height / s)));
    for (int k = 0; k <= lines; ++k) {
        const float t = float(k) / float(lines);
        const Eigen::Vector3f p = a + t * (c - a), q = b + t * (c - b);
        const int n = std::max(1, int(std::ceil((1.0f - t) * L / s)));
        for (int j = 0; j <= n; ++j) emit(p + (q - p) * (float(j) / float(n)));
    }
}

}  // namespace

std::vector<Eigen::Vector3f> surfaceUnderTop(const PartModel& part,
                                             const Eigen::Isometry3d& T_world_part,
                                             const pickcell::RangeMap& grid,
                                             const std::vector<Eigen::Vector3f>& top,
                                             double spacing_mm) {
    std::vector<Eigen::Vector3f> out;
    const GridSpec& g = grid.grid;
    if (grid.empty() || g.x_spacing_mm == 0.0 || grid.row_info.size() != std::size_t(grid.rows()) ||
        !(spacing_mm > 0.0))
        return out;
    // Rows by y (the stage's steps need not be even), to find a sample's cell.
    std::vector<std::pair<double, int>> rows;
    for (int r = 0; r < grid.rows(); ++r) rows.emplace_back(grid.row_info[std::size_t(r)].y_mm, r);
    std::sort(rows.begin(), rows.end());
    auto cellOf = [&](const Eigen::Vector3f& p) -> int64_t {
        const long col = std::lround((p.x() - g.x_origin_mm) / g.x_spacing_mm);
        auto it = std::lower_bound(rows.begin(), rows.end(), std::make_pair(double(p.y()), -1));
        if (it == rows.end() ||
            (it != rows.begin() && p.y() - std::prev(it)->first < it->first - p.y()))
            --it;
        return int64_t(it->second) * (int64_t(1) << 32) + col;
    };
    std::unordered_map<int64_t, float> top_z;
    for (const Eigen::Vector3f& p : top) top_z[cellOf(p)] = p.z();
    // One sample per voxel of half the spacing: a fine mesh's small triangles
    // would otherwise each give their corners again. A point of a face is
    // then within 1.6 spacings of a sample (within spacing / sqrt 2 of a
    // triangle's sample, which is within a voxel's diagonal of a kept one).
    std::unordered_set<uint64_t> voxels;
    const double voxel_mm = 0.5 * spacing_mm;
    auto voxelOf = [&](const Eigen::Vector3f& p) {
        const auto k = [&](float v) {
            return uint64_t(int64_t(std::floor(v / voxel_mm)) & 0x1fffff);
        };
        return (k(p.x()) << 42) | (k(p.y()) << 21) | k(p.z());
    };
    const Mesh mesh = transformed(part.mesh, T_world_part);
    for (const Eigen::Vector3i& f : mesh.triangles)
        sampleTriangle(mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]],
                       float(spacing_mm), [&](const Eigen::Vector3f& p) {
                           const auto it = top_z.find(cellOf(p));
                           if (it != top_z.end() && p.z() >= it->second - 0.5f) return;
                           if (voxels.insert(voxelOf(p)).second) out.push_back(p);
                       });
    return out;
}

}  // namespace pickcell::sim
