#include "matching/icp.h"

#include <algorithm>
#include <cmath>

namespace pickcell {
namespace {

// Partner of p' on the grid. On the footprint: the closest cluster cell of the
// 3 x 3 window around the projection, and its normal (projective association,
// no search structure over the scene). Off the footprint: the nearest
// footprint cell, along the line to it.
// A step: the surface under p' is far from it in height (e.g. a template point
// of an upper level over the lower level). Its partner is the closest cell in a
// +-kStepWindow window, if closer than the surface below: the pull across the
// unseen step wall that constrains x, y and yaw of flat, stepped parts.
constexpr int kStepWindow = 3;
// A template outline point is held to the cluster's outline if that is at
// most this many cells away; farther, it is an outline the scene does not
// have there (e.g. a shadow edge of the template scan), and pulling it would
// be a bias (outside, the footprint pull of partner() still draws it in).
// 100 scenes: a reach of 1 cell against 2 took the rotation p95 from 0.55 to
// 0.42 deg (blobs, whose outlines are partly shadow edges, gain most).
constexpr float kOutlineReachCells = 1.0f;

// Half extent of a grid cell along the unit direction u (support function of
// the dx x dy rectangle).
double halfExtent(const ClusterView& v, const Eigen::Vector3d& u) {
    return 0.5 * (std::abs(u.x()) * v.projection.dx_mm + std::abs(u.y()) * v.projection.dy_mm);
}

bool acrossStep(const ClusterView& v, const Eigen::Vector3d& p, int rc, int cc, double e,
                Correspondence& c) {
    double best = e * e;
    int best_i = -1;
    for (int r = std::max(0, rc - kStepWindow); r <= std::min(v.rows - 1, rc + kStepWindow); ++r) {
        for (int k = std::max(0, cc - kStepWindow); k <= std::min(v.cols - 1, cc + kStepWindow);
             ++k) {
            const int i = r * v.cols + k;
            if (!v.valid(i)) continue;
            const double d = (v.points[i].cast<double>() - p).squaredNorm();
            if (d < best) best = d, best_i = i;
        }
    }
    if (best_i < 0) return false;
    const Eigen::Vector3d centre = v.points[best_i].cast<double>();
    const double n = std::sqrt(best);
    if (n < 1e-9) return false;
    c.u = (p - centre) / n;
    c.b =
        centre + std::min(halfExtent(v, c.u), n) * c.u;  // the cell's border, as off the footprint
    return true;
}

bool partner(const ClusterView& v, const Eigen::Vector3d& p, double gate, bool outline_point,
             Correspondence& c, bool& on_surface) {
    int row, col;
    if (!v.projection.cell(p, &row, &col)) return false;
    row -= v.row0, col -= v.col0;
    const int rc = std::clamp(row, 0, v.rows - 1), cc = std::clamp(col, 0, v.cols - 1);
    const int centre = rc * v.cols + cc;
    if (rc == row && cc == col && v.valid(centre)) {
        // The projected cell itself (projective association): a search for the
        // closest cell of the 3 x 3 window would let a point slide one cell over
        // a step without any pull, a dead zone of one cell at every step. Only
        // a cell without a normal takes the closest one of its window instead.
        int best_i = std::isnan(v.normals[centre].x()) ? -1 : centre;
        if (best_i < 0) {
            double best = std::numeric_limits<double>::infinity();
            for (int r = std::max(0, rc - 1); r <= std::min(v.rows - 1, rc + 1); ++r) {
                for (int k = std::max(0, cc - 1); k <= std::min(v.cols - 1, cc + 1); ++k) {
                    const int i = r * v.cols + k;
                    if (!v.valid(i) || std::isnan(v.normals[i].x())) continue;
                    const double d = (v.points[i].cast<double>() - p).squaredNorm();
                    if (d < best) best = d, best_i = i;
                }
            }
        }
        if (best_i >= 0) {
            c.b = v.points[best_i].cast<double>();
            c.u = v.normals[best_i].cast<double>();
            const double e = c.u.dot(p - c.b);
            if (std::abs(e) > gate && acrossStep(v, p, rc, cc, e, c)) {
                on_surface = false;
                return true;
            }
            on_surface = true;
            return true;
        }
    }
    // Off the footprint. An outline point near the outline is held by its
    // outline residual alone (outlinePartner), which continues this pull
    // inside the footprint without the jump of a nearest-cell partner.
    if (outline_point && rc == row && cc == col &&
        std::abs(v.outline_distance[centre] + 0.5f) <= kOutlineReachCells)
        return false;
    // The surface ends half a cell beyond the last cell
    // centre, so the partner is that cell's border along u, not its centre:
    // b = centre + h(u) u with h(u) = (|u_x| dx + |u_y| dy) / 2 the half extent
    // of the cell along u. The residual then grows from 0 where the point
    // leaves the footprint, so the pull has no jump and the ICP can settle.
    const int j = v.nearest[centre];
    if (j < 0) return false;
    const Eigen::Vector3d centre_point = v.points[j].cast<double>();
    const Eigen::Vector3d d = p - centre_point;
    const double n = d.norm();
    if (n < 1e-9) return false;
    c.u = d / n;
    c.b = centre_point + std::min(halfExtent(v, c.u), n) * c.u;
    on_surface = false;
    return true;
}

// The outline residual of a template outline point p': the cluster's signed
// outline distance f (bilinear in the window, cells) at p''s projection, plus
// half a cell, because outline points are centres of the template's last
// cells and belong half a cell inside the outline. Linearised at p' as
// u^T (p - b), u the unit gradient of f in the plane and b = p' - u (f + 1/2)
// cell_mm, it is one more correspondence of (1) in icp_cost.h, renewed every
// round like the others. It holds the outline from both sides, to a fraction
// of a cell: a flat top fixes z, roll and pitch, and only this fixes x, y, yaw.
bool outlinePartner(const ClusterView& v, const Eigen::Vector3d& p, Correspondence& c) {
    if (v.projection.pinhole) return false;  // a camera cloud has no footprint outline
    const Eigen::Vector2d uv = v.projection.project(p);
    if (!uv.allFinite()) return false;
    const double x = uv.x() - v.col0, y = uv.y() - v.row0;
    const int c0 = static_cast<int>(std::floor(x)), r0 = static_cast<int>(std::floor(y));
    if (r0 < 0 || c0 < 0 || r0 + 1 >= v.rows || c0 + 1 >= v.cols) return false;
    const double fx = x - c0, fy = y - r0;
    const float* f = v.outline_distance.data() + r0 * v.cols + c0;
    const double f00 = f[0], f01 = f[1], f10 = f[v.cols], f11 = f[v.cols + 1];
    const double value = (1 - fy) * ((1 - fx) * f00 + fx * f01) + fy * ((1 - fx) * f10 + fx * f11);
    if (std::abs(value + 0.5) > kOutlineReachCells) return false;
    // Gradient in cells per cell, then per mm through the grid's slopes.
    const double gc = (1 - fy) * (f01 - f00) + fy * (f11 - f10);
    const double gr = (1 - fx) * (f10 - f00) + fx * (f11 - f01);
    const Eigen::Vector2d g(gc * v.projection.ax, gr * v.projection.ay);  // cells per mm
    const double n = g.norm();
    if (n < 1e-9) return false;
    c.u = Eigen::Vector3d(g.x() / n, g.y() / n, 0.0);
    c.b = p - c.u * ((value + 0.5) / n);
    return true;
}

}  // namespace

bool IcpOptions::IsValid(std::string* error) const {
    std::string e;
    if (max_iterations < 1) e = "max_iterations < 1";
    if (!(gate_end_mm > 0.0 && gate_start_mm >= gate_end_mm)) e = "need 0 < gate_end <= gate_start";
    if (!(gate_shrink > 0.0 && gate_shrink <= 1.0)) e = "gate_shrink outside (0, 1]";
    if (min_correspondences < 6) e = "min_correspondences < 6 (a pose has 6 dof)";
    if (outline_points < 0) e = "outline_points < 0";
    if (error) *error = e;
    return e.empty();
}

int associate(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
              const CentredPose& pose, double gate_mm, double score_scale_mm,
              std::vector<Correspondence>& corr, double* score, int outline_points) {
    const Eigen::Matrix3d R = pose.q.toRotationMatrix();
    // Reciprocal squared scales: the weights below are on the ICP's hot path
    // (a division per point fewer).
    const double inv_scale2 = 1.0 / (0.25 * gate_mm * gate_mm);
    const double inv_score2 = 1.0 / (score_scale_mm * score_scale_mm);
    const std::size_t n_outline = std::min<std::size_t>(std::max(outline_points, 0), a.size());
    corr.resize(a.size() + n_outline);
    int accepted = 0;
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        // Built in a local and stored once: read back from the vector, the
        // partner's fields stalled on store forwarding (the profile's top).
        const Eigen::Vector3d p = R * a[i] + pose.t;
        Correspondence c;
        c.a = a[i];
        bool on_surface = false;
        if (partner(cluster, p, gate_mm, i < n_outline, c, on_surface)) {
            const double e2 = std::pow(c.u.dot(p - c.b), 2);
            if (score && on_surface) sum += 1.0 / (1.0 + e2 * inv_score2);
            if (e2 <= gate_mm * gate_mm) {
                c.s = 1.0 / std::sqrt(1.0 + e2 * inv_scale2);  // sqrt of the Cauchy weight
                ++accepted;
            }
        }
        corr[i] = c;
        if (i >= n_outline) continue;
        Correspondence o;  // the outline residual of an outline point
        o.a = a[i];
        if (outlinePartner(cluster, p, o)) {
            const double e2 = std::pow(o.u.dot(p - o.b), 2);
            if (e2 <= gate_mm * gate_mm) o.s = 1.0 / std::sqrt(1.0 + e2 * inv_scale2);
        }
        corr[a.size() + i] = o;
    }
    if (score) *score = a.empty() ? 0.0 : sum / a.size();
    return accepted;
}

namespace {

// One Ceres solve for the whole ICP, its rounds being Levenberg-Marquardt
// iterations: the correspondences are renewed whenever Ceres evaluates the
// Jacobian (at the start and at each accepted point) and kept while it tries a
// step (the candidate's cost). So each step is computed and tried on its start
// point's correspondences, as with a solve per round, which also evaluated a
// Jacobian at every accepted point only to discard it and set the solver up
// every round: one alignment 2.0-2.5 -> 1.4-1.7 ms, the 13 x 8 workload on 2
// threads 168-182 -> 146-152 ms (bench_matching 5, old and new binaries
// alternating), poses equal to the printed digits.
struct Rounds : ceres::EvaluationCallback {
    const std::vector<Eigen::Vector3d>* a = nullptr;
    const ClusterView* cluster = nullptr;
    const IcpOptions* options = nullptr;
    std::vector<Correspondence>* corr = nullptr;
    bool renew = false;
    int associations = 0;  // rounds started
    CentredPose current;   // the point of the last association: Ceres' current iterate
    double gate = 0.0;     // gate of the current round
    bool too_few = false;

    void PrepareForEvaluation(bool evaluate_jacobians, bool) override {
        renew = evaluate_jacobians;
    }
    double gateOf(int k) const {
        return std::max(options->gate_end_mm,
                        options->gate_start_mm * std::pow(options->gate_shrink, k));
    }
    // Called from the cost function with the pose Ceres evaluates.
    void associateAt(const double* q, const double* t) {
        if (!renew) return;
        renew = false;
        gate = gateOf(associations++);
        const CentredPose pose{Eigen::Quaterniond(q[3], q[0], q[1], q[2]),
                               Eigen::Vector3d(t[0], t[1], t[2])};
        current = pose;
        too_few = associate(*a, *cluster, pose, gate, options->gate_end_mm / 2, *corr, nullptr,
                            options->outline_points) < options->min_correspondences;
    }
};

class RoundCost final : public ceres::CostFunction {
  public:
    RoundCost(Rounds* rounds, const std::vector<Correspondence>* corr)
        : rounds_(rounds), cost_(corr) {
        set_num_residuals(cost_.num_residuals());
        *mutable_parameter_block_sizes() = cost_.parameter_block_sizes();
    }
    bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
        rounds_->associateAt(x[0], x[1]);
        return cost_.Evaluate(x, residuals, jacobians);
    }

  private:
    Rounds* rounds_;
    IcpCost cost_;
};

// Ends a solve: converged once the gate is at its floor and a round's step
// is below both tolerances (a rejected step, no move, counts as one), aborted
// on too few correspondences. A step rejected before the gate's floor ends the
// solve for a restart that re-associates at the start point with the next,
// tighter gate (Ceres would retry a shorter step from the old correspondences).
struct Convergence : ceres::IterationCallback {
    const Rounds* rounds = nullptr;
    const IcpOptions* options = nullptr;
    CentredPose before;
    int attempts_before = 0;  // steps of the earlier solves
    int attempts = 0;         // steps so far
    double last_gate = 0.0;   // gate of the last step's correspondences
    bool converged = false, checked = false, stopped = false, restart = false;

    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
        if (rounds->too_few) return ceres::SOLVER_ABORT;
        if (it.iteration == 0) return ceres::SOLVER_CONTINUE;
        attempts = attempts_before + it.iteration;
        // The step's correspondences: the latest, or those before them if the
        // accepted point has renewed them already.
        last_gate = rounds->gateOf(rounds->associations - (it.step_is_successful ? 2 : 1));
        const bool floor = last_gate <= options->gate_end_mm;
        if (!it.step_is_successful) {
            converged = floor;
            restart = !floor;
            return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
        }
        const Eigen::Quaterniond q_after = rounds->current.q;
        const Eigen::Vector3d t_after = rounds->current.t;
        const double dt = (t_after - before.t).norm();
        Eigen::AngleAxisd step(q_after * before.q.conjugate());
        Eigen::Vector3d omega = step.angle() * step.axis();
        if (options->free_axis.squaredNorm() > 0) {
            const Eigen::Vector3d axis = (q_after * options->free_axis).normalized();
            omega -= omega.dot(axis) * axis;
        }
        before = {q_after, t_after};
        if (floor && dt < options->translation_tol_mm && omega.norm() < options->rotation_tol_rad) {
            converged = true;
            return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
        }
        if (!checked && options->check && options->check_round > 0 &&
            attempts >= options->check_round) {
            checked = true;
            if (!options->check(before)) {
                stopped = true;
                return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
            }
        }
        return ceres::SOLVER_CONTINUE;
    }
};

}  // namespace

IcpSummary alignIcp(const std::vector<Eigen::Vector3d>& a, const ClusterView& cluster,
                    const CentredPose& initial, const IcpOptions& options) {
    IcpSummary out;
    out.pose = initial;
    if (!options.IsValid(&out.message)) return out;
    if (!cluster.ok) {
        out.message = "cluster view is not usable";
        return out;
    }
    std::vector<Correspondence> corr(a.size() +
                                     std::min<std::size_t>(options.outline_points, a.size()));
    double x_q[4] = {initial.q.x(), initial.q.y(), initial.q.z(), initial.q.w()};
    double x_t[3] = {initial.t.x(), initial.t.y(), initial.t.z()};
    Rounds rounds;
    rounds.a = &a, rounds.cluster = &cluster, rounds.options = &options, rounds.corr = &corr;
    ceres::Problem::Options po;
    po.evaluation_callback = &rounds;
    ceres::Problem problem(po);
    problem.AddParameterBlock(x_q, 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(x_t, 3);
    problem.AddResidualBlock(new RoundCost(&rounds, &corr), nullptr, x_q, x_t);

    Convergence convergence;
    convergence.rounds = &rounds, convergence.options = &options;
    convergence.before = initial;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    // Levenberg-Marquardt damps by diag(J^T J) already, and a step is near
    // Gauss-Newton (below): scaling J's columns changes nothing but costs a
    // pass over J every round (4 % of an alignment).
    so.jacobi_scaling = false;
    so.num_threads = 1;  // the pairs are the parallel unit
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    // Only our test ends the solve: Ceres' own tests compare costs of different
    // correspondence sets once the set is renewed.
    so.function_tolerance = 0.0;
    so.gradient_tolerance = 0.0;
    so.parameter_tolerance = 0.0;
    // Every round takes the step of the initial trust region, as a fresh solve
    // per round did (a round may not inherit a damping its predecessor's
    // correspondences earned): near Gauss-Newton, mu = 1e-4.
    so.max_trust_region_radius = so.initial_trust_region_radius;
    // The candidate's cost is on its start point's correspondences, the costs
    // Ceres compares a candidate with come from earlier sets: against the
    // highest cost of the solve (non-monotonic steps over the whole solve) a
    // Gauss-Newton step is taken as a fresh solve per round took it. The
    // iterate is Rounds::current, not the lowest-cost point Ceres returns.
    so.use_nonmonotonic_steps = true;
    so.max_consecutive_nonmonotonic_steps = options.max_iterations;
    so.callbacks.push_back(&convergence);
    for (;;) {
        so.max_num_iterations = options.max_iterations - convergence.attempts;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        if (rounds.too_few) {
            out.iterations = std::max(convergence.attempts, 1);
            out.message = "too few correspondences";
            return out;
        }
        if (!summary.IsSolutionUsable()) {
            out.message = "ceres: " + summary.message;
            return out;
        }
        convergence.attempts = convergence.attempts_before +
                               std::max(0, static_cast<int>(summary.iterations.size()) - 1);
        if (!convergence.restart || convergence.attempts >= options.max_iterations) break;
        // The next solve starts at the iterate by renewing the correspondences,
        // with the next gate.
        convergence.restart = false;
        const Eigen::Quaterniond& q = rounds.current.q;
        x_q[0] = q.x(), x_q[1] = q.y(), x_q[2] = q.z(), x_q[3] = q.w();
        for (int k = 0; k < 3; ++k) x_t[k] = rounds.current.t[k];
        convergence.attempts_before = convergence.attempts;
    }
    out.iterations = convergence.attempts;
    out.converged = convergence.converged;
    out.stopped = convergence.stopped;
    out.message = out.converged ? "converged"
                  : out.stopped
                      ? "stopped by the check after " + std::to_string(out.iterations) + " rounds"
                      : "did not converge within max_iterations";
    const double gate = convergence.last_gate > 0.0 ? convergence.last_gate : rounds.gateOf(0);
    out.pose.q = rounds.current.q.normalized();
    out.pose.t = rounds.current.t;
    out.gate_mm = gate;
    out.inliers = associate(a, cluster, out.pose, gate, options.gate_end_mm / 2, corr, &out.score,
                            options.outline_points);
    double ss = 0.0;  // over the surface pairs that `inliers` counts, not the outline ones
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Correspondence& c = corr[i];
        if (c.s > 0.0) ss += std::pow(c.u.dot(out.pose.q * c.a + out.pose.t - c.b), 2);
    }
    out.rms_mm = out.inliers > 0 ? std::sqrt(ss / out.inliers) : out.rms_mm;
    return out;
}

}  // namespace pickcell
