#pragma once
#include <string>

namespace pickcell {

// `matching`: template-to-cluster identification and ranking (method.md §4).
struct MatchingParams {
    double min_overlap_percent = 70.0;  // OF threshold of the candidate set M
    double max_error_mm = 1.0;          // EF above this: not assigned, whatever the OF
    int threads = 0;                    // worker threads, 0 = all cores
    std::string pick_order = "highest";  // highest: topmost part first; best: lowest EF first

    template <class V>
    void visit(V& v) {
        v.number("min_overlap_percent", min_overlap_percent,
                 "OF a template needs to be a candidate", 0.0, 100.0, "%");
        v.number("max_error_mm", max_error_mm, "EF above this never gives a pick", 0.0, 100.0,
                 "mm");
        v.number("threads", threads, "worker threads, 0 = all cores", 0, 256, "");
        v.choice("pick_order", pick_order, "order of the picks", {"highest", "best"});
    }
};

}  // namespace pickcell
