#include "app/cell/template_check.h"

#include "matching/match.h"

namespace pickcell {

TemplateCheckResult checkTemplates(const std::vector<Template>& templates,
                                   const MatchingParams& matching,
                                   const TemplateCheckParams& params) {
    TemplateCheckResult out;
    if (templates.empty()) {
        out.message = "the database has no templates";
        return out;
    }
    for (std::size_t a = 0; a < templates.size(); ++a) {
        const RangeMap& scene = templates[a].map;
        CellIndices cells;
        for (std::size_t i = 0; i < scene.size(); ++i) {
            if (scene[static_cast<CellIndex>(i)].valid())
                cells.push_back(static_cast<CellIndex>(i));
        }
        if (cells.empty()) {
            out.message = "template " + std::to_string(templates[a].id) +
                          " has no organised map to use as a scene";
            return out;
        }
        const MatchResult m = matchClusters(scene, {cells}, templates, matching);
        if (!m.ok) {
            out.message = "matching failed: " + m.message;
            return out;
        }
        const std::vector<TemplateScore>& scores = m.clusters.front().scores;
        const TemplateScore& own = scores[a];
        for (std::size_t b = 0; b < templates.size(); ++b) {
            const TemplateScore& s = scores[b];
            TemplatePairCheck c;
            c.scene = static_cast<int>(a);
            c.aligned = static_cast<int>(b);
            c.overlap_percent = s.overlap_percent;
            c.error_mm = s.error_mm;
            c.candidate = s.candidate;
            if (a == b) {
                if (!(s.usable && s.overlap_percent >= params.self_min_overlap_percent &&
                      s.error_mm <= params.self_max_error_mm))
                    ++out.weak_templates;
                out.self.push_back(c);
                continue;
            }
            c.ambiguous = templates[a].part != templates[b].part && s.usable && s.candidate &&
                          s.error_mm <= own.error_mm + params.error_margin_mm;
            out.ambiguous_pairs += c.ambiguous ? 1 : 0;
            out.pairs.push_back(c);
        }
    }
    out.ok = true;
    out.message = std::to_string(templates.size()) + " templates, " +
                  std::to_string(out.ambiguous_pairs) + " ambiguous pairs, " +
                  std::to_string(out.weak_templates) + " templates failing their self check";
    return out;
}

}  // namespace pickcell
