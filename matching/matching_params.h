#pragma once
#include <string>

namespace pickcell {

// `matching`: template-to-cluster identification, pose and ranking (method.md §4).
struct MatchingParams {
    // --- selection (method.md §4: M = {OF >= threshold}, lowest EF wins) ---
    double min_overlap_percent = 70.0;  // OF a template needs to be a candidate, %
    // Scene surfaces outside the cluster within this of the aligned template
    // count as the cluster's in the disparity map (disparity.h), mm; 0 = off.
    double join_tolerance_mm = 0.3;
    double max_error_mm = 1.0;  // EF above this: not assigned, whatever the OF, mm
    // Rasterised onto the scene's grid, a template's top surface leaves cells
    // without a sample of its own (the two grids do not align); where a point
    // of a wall or of a face under that top falls into such a cell, the cell
    // would report that lower point. A template cell farther from the sensor
    // than most of its 8 neighbours by more than this is such a hidden point:
    // it is filled from its neighbours like an empty cell (disparity.h), mm;
    // 0 = off. A T part on its side: 0.4 % of its cells, up to 30 mm low,
    // made its EF 0.99 mm at a pose 0.03 mm right (0.04 mm without them).
    double hidden_step_mm = 1.0;
    // Candidates whose EF is within this of the lowest are a tie (EF at the
    // range noise floor), broken by the higher OF, mm; 0 = the paper's rule.
    double ef_tie_mm = 0.02;
    // The winner's part must explain clearly more than any other part's
    // candidate: another part's candidate with an OF within this of the
    // winner's (or above it) makes the identity ambiguous, and the cluster is
    // left unassigned, %; 0 = off. A T part's half fits an L bracket's face
    // as tightly (EF) as the T's own template fits it loosely. 100 scenes
    // with templates at four yaws per face: wrong parts won at OF 1.4 below
    // to 13 above the other part's; right parts led every other part's
    // candidate by 5.3 or more (docs/evaluation.md).
    // And a candidate of another part whose OF exceeds the winner's by more
    // than this is that part (its lowest EF): a T part on its side, OF 99,
    // lost on EF to an L bracket's face fitting it at OF 82-88.
    double ambiguity_margin_percent = 5.0;
    // A winner made from a model is picked only if every other template of
    // its part and face (its scans at other yaws) that fits as well
    // (candidate, EF within ef_tie_mm) puts the model's origin within this of
    // the winner's: else the data do not fix
    // the pose (an L bracket on both arm tips slides along its ridge: four
    // scans of it at four yaws, EF 0.043 mm each, 0.4-1.3 mm off the truth),
    // mm; 0 = off.
    double pose_consensus_mm = 0.5;
    int threads = 0;                     // worker threads, 0 = all cores
    std::string pick_order = "highest";  // highest: topmost part first; best: lowest EF first

    // --- safety gate (matching/cover_check.h) ---
    // A cluster whose aligned template has more than max_covered_cells cells
    // under another surface (nearer the sensor by more than cover_margin_mm)
    // is covered: no pick. 0.5 mm (25 sigma of the range noise): at 1 mm two
    // blobs whose neighbours rest 0.5-1 mm over their flank were picked
    // (100 scenes: 2 false picks fewer, 2 right picks fewer than at 1 mm).
    double cover_margin_mm = 0.5;
    int max_covered_cells = 2;
    // An aligned template over whose footprint the sensor saw a surface
    // farther away (by cover_margin_mm) in more than this share of its cells
    // cannot be where it is aligned (the sensor would have seen it): no
    // candidate. Right poses: <= 1.1 % (100 scenes); wrong parts: >= 5.7 %.
    double max_seen_through_percent = 2.0;
    // A winner whose cluster's surface goes on past its aligned outline, at
    // the height of the outline's top, in more than this share of the ring
    // 2-3 cells outside it (continuedCells) is not the part: the template
    // fits a piece of something larger (a box's face on the visible half of
    // a disc beside it: 28-70 %), and the next candidate is ranked instead.
    // Right winners: at most 13 % (seeds 1-100 and, at high clutter,
    // 3001-3040), 99 % of them under 3.2 %. 100 = off.
    double max_continued_percent = 15.0;
    // A part of whose aligned footprint the sensor saw nothing (shadow, no
    // data) in more than this share is not picked either: what hides there
    // may lie over it (a leaning part is often seen as a shadow only). 100
    // scenes: covered parts picked at 21-24 % unseen; right picks: 95 % of
    // them under 10 %, 3 of 442 above 20 %.
    double max_unseen_percent = 20.0;
    // all: every pick also needs no other surface higher than its outline
    // within clearance_cells of it (crowdingCells: a neighbour over or
    // pressed against a flank, which the cover test, over the silhouette
    // shrunk by one cell and 0.5 mm above it, misses when the overhang is a
    // few cells or lower than the part's top). overruled: only the joined and
    // reviewed matches below. `eval --scenes 100 --seed 1`: overruled 455
    // picks, 12 false; all 413 picks, 5 false. unidentified: every pick, but
    // a higher surface that another identified part's aligned model holds
    // (within a cell, at its height) is not counted; instead no other posed
    // model may come within crowding_model_reach_cells of the pick's own,
    // higher (modelNearOverCells): a neighbour the scene shows pressed
    // against the part, once identified, answers with its model, a cell to
    // spare for the models' sampling. Five sets (docs/evaluation.md), all ->
    // unidentified: picks 1 096 -> 1 134, the same one false (5009); reach 0:
    // 1 142, the same.
    std::string crowding_check = "unidentified";
    int crowding_model_reach_cells = 1;
    // all: every pick also needs no unseen cell of its aligned footprint in a
    // shadow that reaches a higher surface (darkContactCells, within
    // clear_shadow_reach_cells): a neighbour's overhang over the part that the
    // sensor did not see. overruled: only the joined and reviewed matches.
    // unidentified: those, and every other pick for a higher surface that no
    // identified part's cells hold (an identified neighbour's aligned model
    // answers for its own overhang: model_cover_check); a joined match faces
    // the one or the other as joined_dark_contact says. `eval --scenes 100
    // --seed 1`: overruled 437 picks, 1 false; unidentified 392, none false;
    // all 348, none false; the same 99 scenes with a right first pick in
    // each. Held out (seeds 2001-2050): 223 picks, 1 false; 199, none.
    std::string dark_contact_check = "unidentified";
    // Every pick also needs no other identified part's aligned model over
    // its own (modelOverCells, more than max_covered_cells cells): an
    // overhang at its outline or in a shadow, which the scan cannot show.
    // `eval --scenes 100 --seed 1`: off 432 picks, 4 false; on 430, 2 false
    // (no right pick lost); seeds 2001-2050 unchanged (223, 1 false).
    bool model_cover_check = true;
    // ... and, where the sensor saw nothing of the part, no such model more
    // than cover_margin_mm higher within this many cells (the posed outlines
    // are a cell or so off; modelNearOverUnseenCells). 0 = off. Seed 5017: a
    // blob's flank over a pin by 7 cells of the truth, in the blob's shadow,
    // the two models sharing 1 cell. Five sets (docs/evaluation.md): 1 cell
    // 1 right pick lost, 5017 still picked at --noise 0.1; 2 cells 2 right
    // picks lost of 1 057, the false one withheld at both noise levels.
    int model_cover_unseen_reach_cells = 2;
    // A cluster with cells this close to the scan's edge may be a part cut by
    // the edge: its identity and pose are not trusted, no pick.
    int edge_margin_cells = 2;

    // --- overruling segmentation's occlusion judgment (match.h) ---
    // Segmentation calls the lower of two touching clusters occluded. That is
    // right for a part under another, but it also drops a part that lies
    // beside a taller one, and the lower piece of a part split at its own step
    // (a knob's foot under its head). Two matches overrule it:
    //  - join_fragments: a cluster is also matched together with its
    //    fragments (clusters under it and nothing else); one part if the
    //    winner explains every piece on its own.
    //  - review_occluded: every unselected cluster is matched on its own too.
    // Either is picked only if the part is in the clear: the usual cover,
    // seen-through and edge tests, at most clear_max_unseen_percent of its
    // footprint and silhouette unseen, and no other surface higher than its
    // outline within clearance_cells of it (a neighbour over or pressed
    // against a flank, which the cover test cannot tell from one beside it).
    // `eval --scenes 100 --seed 1`, both off -> on: found 67.2 -> 76.2 %,
    // 442 -> 475 picks, false picks 12 -> 12 (the same ones). Review alone:
    // 27 more right picks; at 2 cells 35 more and 2 false (discs a neighbour
    // overhangs by 11-14 cells); at 4 cells 22 more; with neither clearance
    // nor unseen limit 72 more and 11 false. Joining without the clear rule:
    // 3 false (covers in shadows).
    bool join_fragments = true;
    // Share of each piece's cells the union's winner must explain (within
    // cover_margin_mm of its top surface) for the pieces to be one part, %.
    double fragment_explained_percent = 90.0;
    //  - join_neighbours: a selected cluster that no template identifies is
    //    also matched together with each unidentified cluster it touches
    //    (across at most neighbour_gap_cells cells of no cluster: a shadow, a
    //    filtered flank), selected or not, in no occlusion relation with it
    //    (a standing bracket's arm top beside its base); one part under the
    //    same rule as fragments, picked only in the clear. A cluster an
    //    identified match's winner explains (same rule) is a piece of that
    //    part too.
    bool join_neighbours = true;
    int neighbour_gap_cells = 170;  // the shadow of a 25 mm step (clear_shadow_reach_cells)
    bool review_occluded = true;
    int clearance_cells = 3;  // 0.45 mm at the simulated camera's 0.15 mm pitch
    double clear_max_unseen_percent = 5.0;
    // ... and none of its unseen cells lies in a dark region that reaches a
    // surface higher than the part within this many cells of it (a cover's
    // overhang hidden in a shadow; darkContactCells). 170 cells = 25 mm: the
    // shadow a 25 mm step casts at 45 degrees.
    int clear_shadow_reach_cells = 170;
    // A joined match (a part segmentation split at its own steps: its
    // fragments lie under its own cluster only) faces that dark-region test
    // against every higher surface (clear), or, when dark_contact_check is
    // unidentified, the one every other pick faces: no shadow on it that
    // reaches a surface no identified part holds (unidentified; an identified
    // neighbour's model answers for its own overhang). `eval --scenes 100
    // --seed 1`: clear 402 picks, unidentified 422, none false either way
    // (docs/evaluation.md: five sets, +44 picks).
    std::string joined_dark_contact = "unidentified";
    // The same choice for a reviewed match (a cluster segmentation judged
    // occluded, matched on its own). Its crowding test stays the raw scene's
    // (clearance_cells): against unidentified surfaces only, that let parts
    // covered by 3-6 cells of a neighbour's edge be picked. Five sets, clear
    // -> unidentified: found 1 611 -> 1 656, picks 1 056 -> 1 095, the same
    // one false (docs/evaluation.md, "A reviewed part's shadows").
    std::string reviewed_dark_contact = "unidentified";
    // The part's own shadows (cover_check.h, selfShadowed): a laser-
    // triangulation sensor cannot see all of a part's top. The camera, at
    // shadow_camera_angle_deg to the laser plane on the shadow_camera_side of
    // it, loses the band behind every step (h tan(angle) long); the laser fan
    // from (shadow_laser_x_mm, shadow_laser_height_mm) lights no cell a higher
    // point of the part stands between it and. Where the aligned model itself
    // hides a cell, no data there is what the sensor shows of any part lying
    // so, and no sign of cover: it is left out of the unseen shares (of the
    // footprint and of the silhouette: max_unseen_percent, the clear rule).
    // The defaults are the simulated camera's; an angle of 0 models no
    // shadow. `eval --scenes 100 --seed 1`: 393 -> 402 picks, none false
    // (docs/evaluation.md).
    double shadow_camera_angle_deg = 45.0;
    std::string shadow_camera_side = "+y";
    double shadow_laser_x_mm = 96.0;
    double shadow_laser_height_mm = 300.0;  // above z = 0; 0 = no laser shadow modelled

    // --- coarse alignment (no initial guess) ---
    // yaw_sweep: parts resting on the plate, template taught on the same face:
    // rotation about z only. principal_axes: general 3D clouds (any rotation).
    std::string coarse_method = "yaw_sweep";
    double yaw_step_deg = 15.0;     // spacing of the yaw hypotheses, deg
    int coarse_candidates = 3;      // hypotheses refined by a short ICP
    int coarse_points = 256;        // template points scoring each hypothesis
    int coarse_icp_points = 300;    // template points of the short ICP per candidate
    int coarse_icp_iterations = 6;  // rounds of the short ICP (gate 4 -> 0.5 mm at 0.7/round)
    // Pairs whose OF after the coarse stage is this far below the threshold
    // skip the fine ICP (they report the coarse OF/EF): most pairs of a
    // cluster are wrong templates, and the fine ICP cannot add 15 points of OF.
    double coarse_reject_margin_percent = 15.0;

    // --- fine alignment (point-to-plane ICP, Ceres) ---
    int fine_points = 1500;                // template points used by the fine ICP
    double fine_boundary_fraction = 0.25;  // share of them on the footprint boundary
    // Hold those boundary points to the cluster's outline (a residual on its
    // signed outline distance, icp.cpp): flat tops get x, y and yaw from it.
    bool fine_outline = true;
    int icp_max_iterations = 20;  // association + solve rounds
    // A fine ICP not converged after this many rounds is scored once (OF, EF);
    // if no further rounds can make it a candidate, it stops there (0 = never).
    // Wrong templates rarely converge and would run every round: in the
    // paper's workload 33 of 46 fine ICPs, all wrong templates, ran all 20.
    int fine_check_round = 6;
    // ... "cannot" on evidence (eval --scenes 40, 700 fine ICPs not converged
    // at round 6): every one that ended a candidate (OF >= 70 %, EF <= 1 mm)
    // had OF >= 67.8 % and EF <= 0.72 mm at round 6. Stop below the OF
    // threshold less this margin, or above this many times max_error_mm.
    double fine_check_overlap_margin_percent = 10.0;
    double fine_check_error_factor = 2.0;
    // ... or with an EF at the check more than this (plus ef_tie_mm) above the
    // EF of the cluster's closest-area template, matched first, if that is an
    // uncontradicted candidate (match.cpp: the bound comes from that one pair,
    // so the result does not depend on the thread count). Evidence as above: no
    // later candidate's EF fell by more than 0.172 mm after round 6. 0 = off.
    double fine_check_ef_margin_mm = 0.3;
    double icp_distance_start_mm = 4.0;    // correspondence gate of the first round, mm
    double icp_distance_end_mm = 0.5;      // floor of the gate, mm (~5 sigma of the noise)
    double icp_distance_shrink = 0.7;      // gate factor per round
    double icp_translation_tol_mm = 2e-3;  // converged when the update is below both, mm
    double icp_rotation_tol_deg = 5e-3;    // deg
    int normal_span_cells = 2;             // cluster normals from neighbours this many cells away
    double crop_margin_mm = 5.0;           // cluster window margin around its cells, mm

    template <class V>
    void visit(V& v) {
        v.number("min_overlap_percent", min_overlap_percent,
                 "OF a template needs to be a candidate", 0.0, 100.0, "%");
        v.number("join_tolerance_mm", join_tolerance_mm,
                 "scene surfaces this close to the aligned template count as the cluster's "
                 "(0 = off)",
                 0.0, 10.0, "mm");
        v.number("hidden_step_mm", hidden_step_mm,
                 "a template cell this far below most of its neighbours is a hidden point, "
                 "filled from them (0 = off)",
                 0.0, 100.0, "mm");
        v.number("max_error_mm", max_error_mm, "EF above this never gives a pick", 0.0, 100.0,
                 "mm");
        v.number("ef_tie_mm", ef_tie_mm,
                 "candidates within this EF of the lowest are a tie, broken by the higher OF "
                 "(0 = the paper's rule)",
                 0.0, 10.0, "mm");
        v.number("ambiguity_margin_percent", ambiguity_margin_percent,
                 "another part's candidate within this OF of the winner leaves the cluster "
                 "unassigned; one above the winner's by more is the winner (0 = off)",
                 0.0, 100.0, "%");
        v.number("pose_consensus_mm", pose_consensus_mm,
                 "templates of the winner's part fitting as well must agree on the model origin "
                 "within this, or no pick (0 = off)",
                 0.0, 100.0, "mm");
        v.number("threads", threads, "worker threads, 0 = all cores", 0, 256, "");
        v.choice("pick_order", pick_order, "order of the picks", {"highest", "best"});
        v.number("cover_margin_mm", cover_margin_mm,
                 "a surface this much above the aligned template covers it", 0.0, 100.0, "mm");
        v.number("max_covered_cells", max_covered_cells,
                 "covered cells of the aligned template above which a cluster is not picked", 0,
                 1000000, "cells");
        v.number("max_seen_through_percent", max_seen_through_percent,
                 "an aligned template the sensor saw through in more of its footprint is no "
                 "candidate",
                 0.0, 100.0, "%");
        v.number("max_continued_percent", max_continued_percent,
                 "a winner whose cluster goes on past its outline at its height in more of the "
                 "ring around it is not the part (100 = off)",
                 0.0, 100.0, "%");
        v.number(
            "max_unseen_percent", max_unseen_percent,
            "a part the sensor saw nothing of in more of its aligned footprint may be covered: "
            "no pick",
            0.0, 100.0, "%");
        v.choice("crowding_check", crowding_check,
                 "which picks need no higher surface within clearance_cells of their outline: "
                 "all, only the joined and reviewed ones (overruled), or all for a surface no "
                 "other identified part's model holds (unidentified)",
                 {"all", "overruled", "unidentified"});
        v.number("crowding_model_reach_cells", crowding_model_reach_cells,
                 "crowding_check unidentified: no pick within this many cells of a higher "
                 "identified model",
                 0, 10, "cells");
        v.choice("dark_contact_check", dark_contact_check,
                 "which picks need no unseen cell in a shadow reaching a higher surface: all, "
                 "only the joined and reviewed ones (overruled), or those and every other pick "
                 "for a surface no identified part holds (unidentified)",
                 {"all", "overruled", "unidentified"});
        v.flag("model_cover_check", model_cover_check,
               "no pick under another identified part's aligned model (more than "
               "max_covered_cells cells)");
        v.number("model_cover_unseen_reach_cells", model_cover_unseen_reach_cells,
                 "an unseen cell of a pick within this many cells of a higher identified model "
                 "counts as under it (0 = off)",
                 0, 10, "cells");
        v.number("edge_margin_cells", edge_margin_cells,
                 "clusters this close to the scan's edge are not picked (0 = off)", 0, 10000,
                 "cells");
        v.flag("join_fragments", join_fragments,
               "match each cluster together with the clusters only it lies over, as one part "
               "if its template explains every piece, picked only in the clear");
        v.number("fragment_explained_percent", fragment_explained_percent,
                 "share of each piece the joined match must explain (within cover_margin_mm)", 0.0,
                 100.0, "%");
        v.flag("join_neighbours", join_neighbours,
               "match an unidentified cluster together with each unidentified cluster it "
               "touches, as one part if its template explains both, picked only in the clear");
        v.number("neighbour_gap_cells", neighbour_gap_cells,
                 "clusters this many cells of no cluster apart still touch (join_neighbours)", 0,
                 1000, "cells");
        v.flag("review_occluded", review_occluded,
               "also match the clusters segmentation judged occluded; pick one only if its "
               "aligned silhouette is in the clear");
        v.number("clearance_cells", clearance_cells,
                 "a joined or reviewed part is picked only if no surface higher than its outline "
                 "lies this close to it",
                 0, 100, "cells");
        v.number("clear_max_unseen_percent", clear_max_unseen_percent,
                 "a joined or reviewed part is picked only if at most this share of its aligned "
                 "footprint and silhouette is unseen",
                 0.0, 100.0, "%");
        v.number("clear_shadow_reach_cells", clear_shadow_reach_cells,
                 "a joined or reviewed part is picked only if no unseen cell of it lies in a "
                 "dark region reaching a higher surface within this distance",
                 0, 10000, "cells");
        v.choice("joined_dark_contact", joined_dark_contact,
                 "the dark-region test of a joined match: the clear rule's (clear), or, with "
                 "dark_contact_check unidentified, every other pick's (unidentified)",
                 {"clear", "unidentified"});
        v.choice("reviewed_dark_contact", reviewed_dark_contact,
                 "the dark-region test of a reviewed match: the clear rule's (clear), or, with "
                 "dark_contact_check unidentified, every other pick's (unidentified)",
                 {"clear", "unidentified"});
        v.number("shadow_camera_angle_deg", shadow_camera_angle_deg,
                 "the camera's angle to the laser plane, for the shadows a part casts on itself "
                 "(0 = not modelled)",
                 0.0, 89.0, "deg");
        v.choice("shadow_camera_side", shadow_camera_side,
                 "the side of the laser plane the camera looks down from", {"+y", "-y"});
        v.number("shadow_laser_x_mm", shadow_laser_x_mm, "x of the laser fan's origin", -1e6, 1e6,
                 "mm");
        v.number("shadow_laser_height_mm", shadow_laser_height_mm,
                 "height of the laser fan's origin (0 = laser shadows not modelled)", 0.0, 1e6,
                 "mm");
        v.choice("coarse_method", coarse_method,
                 "yaw_sweep: parts on the plate (rotation about z); principal_axes: any 3D "
                 "rotation",
                 {"yaw_sweep", "principal_axes"});
        v.number("yaw_step_deg", yaw_step_deg, "spacing of the yaw hypotheses", 1.0, 90.0, "deg");
        v.number("coarse_candidates", coarse_candidates, "hypotheses refined by a short ICP", 1, 64,
                 "");
        v.number("coarse_points", coarse_points, "template points scoring each hypothesis", 16,
                 100000, "points");
        v.number("coarse_icp_points", coarse_icp_points,
                 "template points of the short ICP per candidate", 16, 100000, "points");
        v.number("coarse_icp_iterations", coarse_icp_iterations, "rounds of the short ICP", 1, 100,
                 "");
        v.number("coarse_reject_margin_percent", coarse_reject_margin_percent,
                 "skip the fine ICP if the coarse OF is this far below the threshold", 0.0, 100.0,
                 "%");
        v.number("fine_points", fine_points, "template points used by the fine ICP", 16, 1000000,
                 "points");
        v.number("fine_boundary_fraction", fine_boundary_fraction,
                 "share of the fine points taken on the template's footprint boundary", 0.0, 1.0,
                 "");
        v.flag("fine_outline", fine_outline,
               "hold the boundary points to the cluster's outline (signed outline distance)");
        v.number("icp_max_iterations", icp_max_iterations, "association + solve rounds", 1, 1000,
                 "");
        v.number("fine_check_round", fine_check_round,
                 "fine ICP rounds after which a pair that cannot become a candidate stops (0 = "
                 "never)",
                 0, 1000, "");
        v.number("fine_check_overlap_margin_percent", fine_check_overlap_margin_percent,
                 "at the check, OF this far below the threshold stops the pair", 0.0, 100.0, "%");
        v.number("fine_check_ef_margin_mm", fine_check_ef_margin_mm,
                 "at the check, EF this much (plus ef_tie_mm) above that of the cluster's "
                 "closest-area template, if a candidate, stops the pair (0 = off)",
                 0.0, 100.0, "mm");
        v.number("fine_check_error_factor", fine_check_error_factor,
                 "at the check, EF above this many times max_error_mm stops the pair", 1.0, 1000.0,
                 "");
        v.number("icp_distance_start_mm", icp_distance_start_mm,
                 "correspondence gate of the first ICP round", 0.01, 1000.0, "mm");
        v.number("icp_distance_end_mm", icp_distance_end_mm, "floor of the correspondence gate",
                 0.001, 1000.0, "mm");
        v.number("icp_distance_shrink", icp_distance_shrink, "gate factor per ICP round", 0.1, 1.0,
                 "");
        v.number("icp_translation_tol_mm", icp_translation_tol_mm,
                 "converged when the translation update is below this", 0.0, 1.0, "mm");
        v.number("icp_rotation_tol_deg", icp_rotation_tol_deg,
                 "converged when the rotation update is below this", 0.0, 1.0, "deg");
        v.number("normal_span_cells", normal_span_cells,
                 "cluster normals from neighbours this many cells away", 1, 10, "cells");
        v.number("crop_margin_mm", crop_margin_mm, "cluster window margin around its cells", 0.0,
                 1000.0, "mm");
    }
};

}  // namespace pickcell
