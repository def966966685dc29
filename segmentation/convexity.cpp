#include "segmentation/convexity.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "segmentation/clustering.h"
#include "segmentation/union_find.h"

namespace pickcell {
namespace {

Eigen::Vector3f vec(const Point3f& p) { return {p.x, p.y, p.z}; }

}  // namespace

ConvexSplit splitByConvexity(const RangeMap& map, const std::vector<CellIndices>& clusters,
                             const ClusteringParams& metric, const ConvexityParams& params) {
    ConvexSplit out;
    if (!params.enabled) {
        out.clusters = clusters;
        out.ok = true;
        out.message = "convexity split disabled";
        return out;
    }
    const int rows = map.rows(), cols = map.cols(), s = params.normal_step;
    const float d2 = static_cast<float>(metric.distance_mm * metric.distance_mm);
    const float cos_max = static_cast<float>(std::cos(params.max_angle_deg * M_PI / 180.0));
    std::vector<int32_t> owner(map.size(), -1);
    for (std::size_t k = 0; k < clusters.size(); ++k) {
        for (CellIndex i : clusters[k]) owner[i] = static_cast<int32_t>(k);
    }
    // Tangent along one axis: from the farthest cells of the same cluster within s
    // steps on either side (one side alone at a border or a hole).
    auto tangent = [&](CellIndex i, int dr, int dc, Eigen::Vector3f* t) {
        const int r = map.rowOf(i), c = map.colOf(i);
        CellIndex lo = i, hi = i;
        for (int k = 1; k <= s; ++k) {
            const int r2 = r + k * dr, c2 = c + k * dc;
            if (r2 >= rows || c2 >= cols || owner[map.index(r2, c2)] != owner[i]) break;
            hi = map.index(r2, c2);
        }
        for (int k = 1; k <= s; ++k) {
            const int r2 = r - k * dr, c2 = c - k * dc;
            if (r2 < 0 || c2 < 0 || owner[map.index(r2, c2)] != owner[i]) break;
            lo = map.index(r2, c2);
        }
        if (lo == hi) return false;
        *t = vec(map[hi]) - vec(map[lo]);
        return true;
    };
    std::vector<Eigen::Vector3f> normal(map.size(), Eigen::Vector3f::Zero());
    for (const CellIndices& cl : clusters) {
        for (CellIndex i : cl) {
            Eigen::Vector3f tx, ty;
            if (!tangent(i, 0, 1, &tx) || !tangent(i, 1, 0, &ty)) continue;
            Eigen::Vector3f n = tx.cross(ty);
            if (!(n.norm() > 0.0f)) continue;
            n.normalize();
            normal[i] = n.z() < 0 ? -n : n;
        }
    }
    // Without a normal on either side there is no evidence of a crease: joined.
    auto concave = [&](CellIndex a, CellIndex b) {
        const Eigen::Vector3f &na = normal[a], &nb = normal[b];
        if (na.isZero() || nb.isZero()) return false;
        return (nb - na).dot(vec(map[b]) - vec(map[a])) < 0.0f && na.dot(nb) < cos_max;
    };
    std::vector<CellIndices> pieces;
    for (const CellIndices& cl : clusters) {
        UnionFind uf(cl.size());
        auto at = [&](CellIndex i) {
            return static_cast<int32_t>(std::lower_bound(cl.begin(), cl.end(), i) - cl.begin());
        };
        for (std::size_t n = 0; n < cl.size(); ++n) {
            const CellIndex a = cl[n];
            const int r = map.rowOf(a), c = map.colOf(a);
            const CellIndex next[2] = {c + 1 < cols ? a + 1 : -1, r + 1 < rows ? a + cols : -1};
            for (CellIndex b : next) {
                if (b < 0 || owner[b] != owner[a]) continue;
                if (!(clusterDistance2(map[a], map[b], metric) < d2)) continue;
                if (concave(a, b)) {
                    ++out.cut_edges;
                } else {
                    uf.unite(static_cast<int32_t>(n), at(b));
                }
            }
        }
        std::vector<int32_t> slot(cl.size(), -1);
        for (std::size_t n = 0; n < cl.size(); ++n) {
            int32_t& p = slot[uf.find(static_cast<int32_t>(n))];
            if (p < 0) {
                p = static_cast<int32_t>(pieces.size());
                pieces.emplace_back();
            }
            pieces[p].push_back(cl[n]);
        }
    }
    for (CellIndices& p : pieces) {
        if (static_cast<int>(p.size()) < metric.min_points) {
            out.dropped_points += static_cast<int>(p.size());
        } else {
            out.clusters.push_back(std::move(p));
        }
    }
    std::sort(out.clusters.begin(), out.clusters.end(),
              [](const CellIndices& a, const CellIndices& b) { return a.front() < b.front(); });
    out.ok = true;
    out.message = std::to_string(out.clusters.size()) + " pieces from " +
                  std::to_string(clusters.size()) + " clusters";
    return out;
}

}  // namespace pickcell
