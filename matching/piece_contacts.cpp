#include "matching/piece_contacts.h"

#include <algorithm>
#include <cstdint>

namespace pickcell {

std::vector<std::vector<int>> touchingPieces(const RangeMap& map,
                                             const std::vector<CellIndices>& anchors,
                                             const std::vector<CellIndices>& others,
                                             const std::vector<uint8_t>& want, int gap_cells) {
    const int na = static_cast<int>(anchors.size());
    std::vector<std::vector<int>> out(anchors.size());
    if (std::none_of(want.begin(), want.end(), [](uint8_t w) { return w != 0; })) return out;
    // Owner raster: piece id per cell, -1 for none.
    std::vector<int32_t> owner(map.size(), -1);
    auto claim = [&](const CellIndices& cells, int id) {
        for (CellIndex i : cells)
            if (owner[static_cast<std::size_t>(i)] < 0) owner[static_cast<std::size_t>(i)] = id;
    };
    for (int k = 0; k < na; ++k) claim(anchors[k], k);
    for (int h = 0; h < static_cast<int>(others.size()); ++h) claim(others[h], na + h);

    const int rows = map.rows(), cols = map.cols();
    constexpr int kStep[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    for (int a = 0; a < na; ++a) {
        if (a >= static_cast<int>(want.size()) || !want[a]) continue;
        std::vector<int>& found = out[static_cast<std::size_t>(a)];
        for (CellIndex i : anchors[a]) {
            const int row = map.rowOf(i), col = map.colOf(i);
            for (const auto& d : kStep) {
                // Walk out of the anchor through cells of no cluster: no data,
                // or data no cluster kept (a steep wall the filter removed).
                for (int s = 1; s <= gap_cells + 1; ++s) {
                    const int r = row + s * d[0], c = col + s * d[1];
                    if (r < 0 || c < 0 || r >= rows || c >= cols) break;
                    const CellIndex n = map.index(r, c);
                    const int o = owner[static_cast<std::size_t>(n)];
                    if (o == a) break;
                    if (o >= 0) {
                        found.push_back(o);
                        break;
                    }
                }
            }
        }
        std::sort(found.begin(), found.end());
        found.erase(std::unique(found.begin(), found.end()), found.end());
    }
    return out;
}

std::vector<PieceUnion> pieceUnions(const std::vector<std::vector<int>>& touching,
                                    const std::vector<uint8_t>& unidentified) {
    std::vector<PieceUnion> out;
    const int na = static_cast<int>(touching.size());
    auto open = [&](int id) {
        return id < static_cast<int>(unidentified.size()) && unidentified[id];
    };
    for (int a = 0; a < na; ++a) {
        if (!open(a)) continue;
        std::vector<int> eligible;
        for (int id : touching[a]) {
            if (!open(id)) continue;
            eligible.push_back(id);
            const bool other_anchor_has_it =
                id < a && std::binary_search(touching[id].begin(), touching[id].end(), a);
            if (!other_anchor_has_it) out.push_back({a, {id}});
        }
        if (eligible.size() > 1) out.push_back({a, eligible});
    }
    return out;
}

}  // namespace pickcell
