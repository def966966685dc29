#include "segmentation/clustering.h"

#include <algorithm>

#include "core/scratch.h"
#include "segmentation/grid_bounds.h"
#include "segmentation/union_find.h"

namespace pickcell {
namespace {

// The member cells as compact rows: member i is cell[i] (row-major, distinct),
// and row r holds members begin[r] .. begin[r + 1] - 1 by column. Every working
// array below is indexed by member, not by cell: the filter keeps about one cell
// in eight, and map-sized arrays (mask, parents, labels, jumps, the bounds' scan)
// cost more to fill than the search itself.
struct Members {
    int rows = 0, cols = 0;
    const CellIndex* cell = nullptr;  // the caller's cells, or `sorted`
    CellIndices sorted;               // only if the caller's are not strictly increasing
    std::vector<int32_t> begin;       // rows + 1
    std::vector<int32_t> col;         // per member
    std::vector<Point3f> point;       // per member, contiguous for the distance tests
    int size() const { return static_cast<int>(col.size()); }
};

void gatherMembers(const RangeMap& map, const CellIndices& cells, Members* m) {
    m->rows = map.rows();
    m->cols = map.cols();
    m->cell = cells.data();
    std::size_t n = cells.size();
    bool increasing = true;
    for (std::size_t i = 1; i < n && increasing; ++i) increasing = cells[i - 1] < cells[i];
    if (!increasing) {  // a duplicate is one member, as it was one cell of the mask
        m->sorted = cells;
        std::sort(m->sorted.begin(), m->sorted.end());
        m->sorted.erase(std::unique(m->sorted.begin(), m->sorted.end()), m->sorted.end());
        m->cell = m->sorted.data();
        n = m->sorted.size();
    }
    m->begin.resize(m->rows + 1);
    m->col.resize(n);
    m->point.resize(n);
    int r = 0;
    m->begin[0] = 0;
    CellIndex row_end = m->cols;  // first cell after row r
    for (std::size_t i = 0; i < n; ++i) {
        const CellIndex a = m->cell[i];
        while (a >= row_end) {
            m->begin[++r] = static_cast<int32_t>(i);
            row_end += m->cols;
        }
        m->col[i] = a - (row_end - m->cols);
        m->point[i] = map[a];
    }
    while (r < m->rows) m->begin[++r] = static_cast<int32_t>(n);
}

// Window radii (grid_bounds.h): a member of column c' with |c' - c| > rc[c] is
// >= d/sx away in x alone, and likewise for rows.
void windowRadii(const GridBounds& bounds, const ClusteringParams& params, std::vector<int>* rc,
                 std::vector<int>* rr) {
    const float d = static_cast<float>(params.distance_mm);
    rc->resize(bounds.x.size());
    rr->resize(bounds.y.size());
    for (int c = 0; c < bounds.x.size(); ++c) (*rc)[c] = bounds.x.radiusFor(c, d / params.scale_x);
    for (int r = 0; r < bounds.y.size(); ++r) (*rr)[r] = bounds.y.radiusFor(r, d / params.scale_y);
}

// The clustering distance test, its scales and d_ThE² converted once per call.
struct Metric {
    ClusterScales scales;
    float d2;  // d_ThE²
    explicit Metric(const ClusteringParams& p)
        : scales(p), d2(static_cast<float>(p.distance_mm) * static_cast<float>(p.distance_mm)) {}
    bool close(const Point3f& a, const Point3f& b) const { return scales.distance2(a, b) < d2; }
};

// The state of the window search (pass 2) over the members.
struct WindowSearch {
    const Members& m;
    const Metric& metric;
    const std::vector<int32_t>& label;  // pass 1 root of each member
    const std::vector<int32_t>& next;   // next member of the row with another label
    UnionFind& uf;

    // Tests member a against the members of one window row from `first` up to
    // column c1, stepping over runs of a's own pass 1 label (already one set).
    // Returns the column of the first member from `first` with another label
    // (cols if none): up to it, the row holds nothing a later member of a's
    // label needs to test.
    int scanRow(int a, int first, int row_end, int c1) {
        const int32_t la = label[a];
        int b = first;
        if (b < row_end && label[b] == la) b = next[b];
        const int clean_to = b < row_end ? m.col[b] : m.cols;
        while (b < row_end && m.col[b] <= c1) {
            if (label[b] == la) {
                b = next[b];
                continue;
            }
            if (metric.close(m.point[a], m.point[b])) uf.unite(a, b);
            ++b;
        }
        return clean_to;
    }
};

// First member of row r at or after column c; `cursor` (in the row) is the
// previous answer, and windows mostly move right.
int firstFrom(const Members& m, int r, int c, int cursor) {
    const int32_t* col = m.col.data();
    const int lo = m.begin[r], hi = m.begin[r + 1];
    if (cursor < hi && col[cursor] < c) return std::lower_bound(col + cursor, col + hi, c) - col;
    if (cursor > lo && col[cursor - 1] >= c) return std::lower_bound(col + lo, col + cursor, c) - col;
    return cursor;
}

// Pass 1: the four forward 8-neighbours (right; below-left, below, below-right),
// which join almost every surface. A neighbour already in a's set (most are,
// through the member before a or the row above) needs no distance test, and
// a's root is kept across its four neighbours.
void joinNeighbours(const Members& m, const Metric& metric, UnionFind& uf) {
    for (int r = 0; r < m.rows; ++r) {
        const int end = m.begin[r + 1];
        const int below_end = r + 1 < m.rows ? m.begin[r + 2] : end;
        int below = end;  // first member of row r + 1 not left of column c - 1
        for (int a = m.begin[r]; a < end; ++a) {
            int32_t root = uf.find(a);
            auto join = [&](int b) {
                const int32_t rb = uf.find(b);
                if (rb == root || !metric.close(m.point[a], m.point[b])) return;
                uf.unite(root, rb);
                root = std::min(root, rb);  // the smaller index becomes the root
            };
            const int c = m.col[a];
            if (a + 1 < end && m.col[a + 1] == c + 1) join(a + 1);
            while (below < below_end && m.col[below] < c - 1) ++below;
            for (int b = below; b < below_end && m.col[b] <= c + 1; ++b) join(b);
        }
    }
}

// next[b]: the first member after b in b's row with another label (the row's
// end if none), so a run of one label inside a window row costs one step.
void nextOtherLabel(const Members& m, const std::vector<int32_t>& label,
                    std::vector<int32_t>* next) {
    next->resize(m.size());
    for (int r = 0; r < m.rows; ++r) {
        int other = m.begin[r + 1];
        for (int b = m.begin[r + 1] - 1; b >= m.begin[r]; --b) {
            if (b + 1 < m.begin[r + 1] && label[b + 1] != label[b]) other = b + 1;
            (*next)[b] = other;
        }
    }
}

// Pass 2: the forward half of each member's window. Pairs (a, b) with b before a
// are tested from b, whose window holds a; pairs already in one set by the pass 1
// snapshot (which only ever merges further) need no test. Most members lie inside
// one surface, where a window holds no other label at all: a scan of the window
// proves, per row, how far to the right it stays free of other labels, and the
// following members of the row with the same label whose windows stay inside
// that clean area are skipped outright (their scan would test nothing).
void joinWindows(WindowSearch& s, const std::vector<int>& rc, const std::vector<int>& rr) {
    const Members& m = s.m;
    std::vector<int> cursor;
    for (int r = 0; r < m.rows; ++r) {
        const int r1 = std::min(m.rows - 1, r + rr[r]);
        cursor.assign(m.begin.begin() + r, m.begin.begin() + r1 + 1);
        bool clean = false;  // [clean_from, clean_to) of rows r .. r1 holds only clean_label
        int32_t clean_label = -1;
        int clean_from = 0, clean_to = 0;
        for (int a = m.begin[r]; a < m.begin[r + 1]; ++a) {
            const int c = m.col[a];
            const int c0 = std::max(0, c - rc[c]), c1 = std::min(m.cols - 1, c + rc[c]);
            if (clean && s.label[a] == clean_label && c0 >= clean_from && c1 < clean_to) continue;
            clean = true;
            clean_label = s.label[a];
            clean_from = c0;
            clean_to = s.scanRow(a, a + 1, m.begin[r + 1], c1);
            for (int r2 = r + 1; r2 <= r1; ++r2) {
                int& first = cursor[r2 - r];
                first = firstFrom(m, r2, c0, first);
                clean_to = std::min(clean_to, s.scanRow(a, first, m.begin[r2 + 1], c1));
            }
        }
    }
}

// Union-find root of every member (the smallest member of its component).
std::vector<int32_t>& memberRoots(const RangeMap& map, const CellIndices& cells, const Members& m,
                                  const ClusteringParams& params) {
    thread_local std::vector<int32_t> parent, label, next;
    thread_local std::vector<int> rc, rr;
    windowRadii(gridBounds(map, cells), params, &rc, &rr);
    const Metric metric(params);
    UnionFind uf(parent, m.size());
    joinNeighbours(m, metric, uf);
    label.resize(m.size());
    for (int a = 0; a < m.size(); ++a) label[a] = uf.find(a);
    nextOtherLabel(m, label, &next);
    WindowSearch search{m, metric, label, next, uf};
    joinWindows(search, rc, rr);
    for (int a = 0; a < m.size(); ++a) label[a] = uf.find(a);
    return label;
}

}  // namespace

std::vector<int32_t>& componentLabels(const RangeMap& map, const CellIndices& cells,
                                      const ClusteringParams& params) {
    thread_local Members members;
    thread_local std::vector<int32_t> label;
    gatherMembers(map, cells, &members);
    const std::vector<int32_t>& root = memberRoots(map, cells, members, params);
    scratch(label, map.size(), int32_t{-1});
    for (int a = 0; a < members.size(); ++a) label[members.cell[a]] = members.cell[root[a]];
    return label;
}

Clustering euclideanClusters(const RangeMap& map, const CellIndices& cells,
                             const ClusteringParams& params) {
    Clustering out;
    thread_local Members members;
    gatherMembers(map, cells, &members);
    // Rewritten in place below (root slots).
    std::vector<int32_t>& root = memberRoots(map, cells, members, params);
    // Roots are each component's smallest member, and members are in row-major
    // order, so visiting them in order meets every root before the rest of its
    // component; the root's slot then stores the component number, encoded as
    // -(number + 2).
    std::vector<CellIndices> components;
    for (int a = 0; a < members.size(); ++a) {
        const int32_t r = root[a];
        if (r == a) {
            root[a] = -static_cast<int32_t>(components.size()) - 2;
            components.push_back({members.cell[a]});
        } else {
            components[-root[r] - 2].push_back(members.cell[a]);
        }
    }
    for (CellIndices& comp : components) {
        if (static_cast<int>(comp.size()) < params.min_points) {
            ++out.noise_clusters;
            out.noise_points += static_cast<int>(comp.size());
        } else {
            out.clusters.push_back(std::move(comp));
        }
    }
    out.ok = true;
    out.message = std::to_string(out.clusters.size()) + " clusters, " +
                  std::to_string(out.noise_clusters) + " noise components";
    return out;
}

}  // namespace pickcell
