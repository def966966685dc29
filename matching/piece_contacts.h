#pragma once
// Which clusters touch a given one on the grid: the candidates for pieces of
// one part that segmentation left apart without an occlusion relation (a
// standing bracket's arm beside its base, both selected; a knob's head beside
// a foot that also lies under a neighbour). matchClusters joins them only if
// one aligned template explains every piece (match.h, join_neighbours).
#include <vector>

#include "core/range_map.h"

namespace pickcell {

// Per cluster of `anchors` (empty list where want[a] is 0): the other pieces
// it touches, as piece ids — k < anchors.size() for anchors[k], anchors.size()
// + h for others[h] — sorted. A piece touches an anchor when one of its cells
// is reached from an anchor cell by a straight row or column step of at most
// gap_cells + 1 cells, all between them of no cluster: without data (the
// strip a wall's shadow leaves unseen), or data no cluster holds (a steep
// flank the filter removed, the plate). Touching only makes two clusters
// candidates for one part; the matcher decides. Cells that belong to several
// clusters count for the first that holds them.
std::vector<std::vector<int>> touchingPieces(const RangeMap& map,
                                             const std::vector<CellIndices>& anchors,
                                             const std::vector<CellIndices>& others,
                                             const std::vector<uint8_t>& want, int gap_cells);

// One candidate part: an anchor cluster with pieces it touches (piece ids as
// above).
struct PieceUnion {
    int anchor = -1;
    std::vector<int> pieces;
};

// The unions to match (match.h, join_neighbours): per anchor that is
// unidentified, each unidentified piece it touches alone (a pair of anchors
// once, from the lower), and all of them at once when there are several (a
// knob's head and foot beside the anchor). touching is touchingPieces';
// unidentified is per piece id.
std::vector<PieceUnion> pieceUnions(const std::vector<std::vector<int>>& touching,
                                    const std::vector<uint8_t>& unidentified);

}  // namespace pickcell
