#include "sim/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <memory>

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

// The top surface at (x, y) and whether the sensor reports it.
struct Sample {
    Hit hit;
    Eigen::Vector3f point{0, 0, 0};
    bool measured = false;  // lit by the laser and seen by the camera
};

class Sensor {
  public:
    Sensor(const SensorParams& p, float z_top) : p_(p), z_top_(z_top) {
        const double th = p.triangulation_angle_deg * kPi / 180.0;
        to_camera_ = Eigen::Vector3f(0.0f, float(std::sin(th)), float(std::cos(th)));
    }

    Sample sample(const RayScene& scene, float x, float y) const {
        Sample s;
        s.hit = scene.intersect({x, y, z_top_}, {0, 0, -1}, 0.0f, kInf);
        if (!s.hit.hit) return s;
        s.point = Eigen::Vector3f(x, y, z_top_ - s.hit.t);
        const Eigen::Vector3f& n = s.hit.normal;
        const Eigen::Vector3f origin = s.point + kLift * n;
        // Lit: the surface faces the fan origin L and the segment to L is free.
        Eigen::Vector3f to_laser =
            Eigen::Vector3f(float(p_.laser_x_mm), y, float(p_.laser_height_mm)) - origin;
        const float d = to_laser.norm();
        to_laser /= d;
        if (n.dot(to_laser) <= 0 || scene.occluded(origin, to_laser, 0.0f, d)) return s;
        // Seen: the surface faces the camera and the ray towards it is free.
        if (n.dot(to_camera_) <= 0 || scene.occluded(origin, to_camera_, 0.0f, kInf)) return s;
        s.measured = true;
        return s;
    }

    // The part a vertical ray meets first below the top hit `first` (a part),
    // or -1 if it meets the plate or nothing. Ignoring the upper part's own
    // triangles keeps faces that touch it exactly (a part lying on another)
    // from being skipped.
    int partBelow(const RayScene& scene, const Sample& first, int n_parts) const {
        const Hit h = scene.intersectExcluding(first.point, {0, 0, -1}, 0.0f, kInf, first.hit.mesh);
        return h.hit && h.mesh < n_parts ? h.mesh : -1;
    }

  private:
    SensorParams p_;
    float z_top_;
    Eigen::Vector3f to_camera_;
};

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
    auto device = std::make_shared<RayDevice>();
    const RayScene rays(device, all);
    const Sensor sensor(p, box.max().z() + 10.0f);
    const StageTrack track = stageTrack(p);
    const PlateTexture texture(p, seed);
    const int rows = p.profiles, cols = p.columns;
    const std::size_t cells = static_cast<std::size_t>(rows) * cols;
    auto xOf = [&](int c) { return float(p.x_origin_mm + p.x_spacing_mm * c); };

    // Pass 1: the ideal height of every cell, its label, and the over-relations.
    std::vector<float> ideal(cells, kNaN);
    std::vector<int16_t> labels(cells, static_cast<int16_t>(kLabelMissing));
    std::vector<std::vector<std::pair<int, int>>> over_pairs(rows);
    tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
        for (int r = range.begin(); r < range.end(); ++r) {
            const float y = float(track.y_mm[r]);
            for (int c = 0; c < cols; ++c) {
                const Sample s = sensor.sample(rays, xOf(c), y);
                if (!s.hit.hit) continue;
                const bool is_part = s.hit.mesh < n_parts;
                if (is_part) {
                    const int below = sensor.partBelow(rays, s, n_parts);
                    if (below >= 0) over_pairs[r].emplace_back(s.hit.mesh, below);
                }
                if (!s.measured) continue;
                const std::size_t i = static_cast<std::size_t>(r) * cols + c;
                ideal[i] = s.point.z();
                if (!is_part) ideal[i] += float(texture.at(s.point.x(), s.point.y()));
                labels[i] = static_cast<int16_t>(is_part ? s.hit.mesh : kLabelPlate);
            }
        }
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
    // over-relations counted per (upper, lower) pair.
    GroundTruth& truth = out.truth;
    truth.rows = rows;
    truth.cols = cols;
    truth.seed = seed;
    truth.y_origin_offset_mm = p.y_origin_offset_mm;
    std::vector<int> over(static_cast<std::size_t>(n_parts) * n_parts, 0);
    for (const auto& row : over_pairs) {
        for (const auto& [a, b] : row) ++over[static_cast<std::size_t>(a) * n_parts + b];
    }
    truth.parts.resize(n_parts);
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
            if (over[static_cast<std::size_t>(j) * n_parts + k] >= p.min_overlap_cells) {
                t.occluded_by.push_back(j);
            }
        }
        // Alone: the same sensor over the part's footprint, nothing else in the scene.
        const RayScene alone(device, {&meshes[k]});
        const Eigen::AlignedBox3f b = bounds(meshes[k]);
        const RowSpan span = rowsCovering(track.y_mm, b.min().y(), b.max().y());
        const int c0 = std::max(0, int(std::floor((b.min().x() - p.x_origin_mm) / p.x_spacing_mm)));
        const int c1 =
            std::min(cols - 1, int(std::ceil((b.max().x() - p.x_origin_mm) / p.x_spacing_mm)));
        std::vector<int> per_row(std::max(0, span.last - span.first + 1), 0);
        tbb::parallel_for(span.first, span.last + 1, [&](int r) {
            for (int c = c0; c <= c1; ++c) {
                if (sensor.sample(alone, xOf(c), float(track.y_mm[r])).measured) {
                    ++per_row[r - span.first];
                }
            }
        });
        for (int n : per_row) t.alone_cells += n;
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

}  // namespace pickcell::sim
