#pragma once
// `template check` (issue #7): would the database confuse two parts?
//
// Every template is used as a scene (its organised cut, all valid cells one
// cluster) and every template is aligned to it with the cell's own matcher
// (matchClusters: coarse sweep, Ceres ICP, OF / EF of method.md §4).
//  - Self: a template aligned to itself must reach OF near 100 % and EF near 0;
//    if not, the matcher cannot even find it in its own teaching scan.
//  - Pair: template B of another part is ambiguous with A when, aligned to A,
//    it is a candidate (OF >= its threshold) and its EF is within
//    error_margin_mm of A's own EF: in a scene of A, B could win, or win on
//    noise.
#include <string>
#include <vector>

#include "matching/matching_params.h"
#include "templates/template.h"

namespace pickcell {

struct TemplateCheckParams {
    double error_margin_mm = 0.3;          // B's EF within this of A's self EF: ambiguous, mm
    double self_min_overlap_percent = 90;  // a template's OF against itself must reach this, %
    double self_max_error_mm = 0.2;        // ... and its EF stay below this, mm
};

struct TemplatePairCheck {
    int scene = -1;                // index of template A (the scene)
    int aligned = -1;              // index of template B (aligned to A)
    double overlap_percent = 0.0;  // OF of B on A, %
    double error_mm = 0.0;         // EF of B on A, mm
    bool candidate = false;        // OF >= B's threshold
    bool ambiguous = false;        // candidate, other part, EF close to A's own
};

struct TemplateCheckResult {
    bool ok = false;  // the check ran (not: the database is good)
    std::string message = "checkTemplates was not called";
    std::vector<TemplatePairCheck> self;   // one per template (scene == aligned)
    std::vector<TemplatePairCheck> pairs;  // every ordered pair of different templates
    int ambiguous_pairs = 0;               // ordered pairs flagged
    int weak_templates = 0;                // templates failing their self check
};

TemplateCheckResult checkTemplates(const std::vector<Template>& templates,
                                   const MatchingParams& matching,
                                   const TemplateCheckParams& params);

}  // namespace pickcell
