// Ranking the templates aligned to one cluster view (method.md §4: OF
// threshold, then lowest EF, and the rules beyond it), and the pose
// consensus of a winner's face. Internal to matchClusters (match.cpp).
#pragma once

#include <string>
#include <vector>

#include "core/range_map.h"
#include "matching/align.h"
#include "matching/cluster_view.h"
#include "matching/match.h"
#include "matching/matching_params.h"
#include "templates/template.h"

namespace pickcell {

// The scores of every template on one cluster view (`alignments`: one per
// template, in template order), ranked: method.md §4's rule and the rules
// beyond it (rank() in ranking.cpp); a winner whose cluster goes on past its
// outline (max_continued_percent) is contradicted and the rest ranked
// again. Assigned if a template wins.
ClusterMatch scoreView(const RangeMap& scene, const ClusterView& view, const Alignment* alignments,
                       const std::vector<PreparedTemplate>& prepared,
                       const std::vector<Template>& templates, const MatchingParams& params);

// Why the winner's pose is not determined by the data, empty if it is:
// another template of its part scanned on the same face (made from the
// model, so the model frames are one, with the same model axis up: the
// face's scans at other yaws) fits as well (a candidate with EF within
// ef_tie_mm) and puts the model origin more than pose_consensus_mm from the
// winner's. The origin of a library part is its centre, which its
// symmetries keep, so right poses of a symmetric part agree too. Templates
// of different faces are not compared: two faces can look alike (a wedge's
// top and bottom are both sloped rectangles) while one of the poses lies
// partly below the plate.
std::string poseUncertainReason(const ClusterMatch& m, const std::vector<Template>& templates,
                                const MatchingParams& params);

// Templates of one view by footprint area, closest to the cluster's first:
// the first is most often the part.
std::vector<int> byAreaGap(const ClusterView& view, const std::vector<PreparedTemplate>& prepared);

// EF of the aligned pair if it is a candidate the sensor did not see through
// and its cluster does not go on past (the rules of scoreView), else +inf.
double candidateError(const RangeMap& scene, const ClusterView& view, const PreparedTemplate& p,
                      const Alignment& a, const MatchingParams& params);

}  // namespace pickcell
