#include "underride/optim/design_optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "underride/common/error.hpp"

namespace underride::optim {
namespace {

constexpr double kMuEFloor = 1e-6;  // 1/μ_e stays finite for a design that dissipates nothing

double ScenarioObjective(const ObjectiveWeights& w, const Performance& p) {
  return w.intrusion * p.mu_d + w.acceleration * p.mu_a + w.energy / std::max(p.mu_e, kMuEFloor);
}

}  // namespace

DesignNlp::DesignNlp(const DesignProblem& problem, const CaseValues& base, const Evaluator& model,
                     const FiniteDifferenceSettings* fd)
    : FiniteDifferenceNlp(fd != nullptr ? *fd : problem.gradient), problem_(problem), base_(base), model_(model) {
  ValidateDesignProblem(problem_, model_.schema());
  for (const auto& v : problem_.variables) {
    if (v.key == "damper.damping_ratio" && base_.Has("damper.coefficient"))
      throw InputError(InputError::Detail{base_.Where("damper.coefficient"), "damper.damping_ratio",
                                          "design variable conflicts with the case's damper.coefficient",
                                          "damper.damping_ratio", "a case without damper.coefficient",
                                          "use damper.coefficient as the design variable, or give the case "
                                          "damper.damping_ratio instead"});
  }
  scenarios_ = EffectiveScenarios();
  epigraph_ = problem_.aggregate == Aggregate::kWorstCase && scenarios_.size() > 1;
  const double q2 = problem_.limits.acceleration;
  const bool want_pulse = problem_.pulse_samples > 0 && (std::isfinite(q2) || problem_.weights.acceleration > 0.0);
  if (!epigraph_ && !want_pulse) return;
  const DesignPoint s = EvaluateDesign(StartDesign());
  if (want_pulse) {
    // The sample window: 1.5 × the start's longest first contact (see the header).
    double tc = 0.0;
    for (const auto& sp : s.scenarios) tc = std::max(tc, sp.performance.contact_end_s);
    const auto k = static_cast<std::size_t>(problem_.pulse_samples);
    if (tc > 0.0) {
      const double dt = 1.5 * tc / static_cast<double>(k);
      for (std::size_t i = 0; i < k; ++i) pulse_times_.push_back(dt * static_cast<double>(i));
      // A model without a trace: the maximum alone.
      if (model_.EvaluateWithTrace(base_, pulse_times_).mu_a_trace.size() != k) pulse_times_.clear();
    }
    if (pulse()) {
      double a_max = 0.0;
      for (const auto& sp : s.scenarios) {
        a_ref_.push_back(std::isfinite(q2) ? q2 : std::max(sp.performance.mu_a, 1e-3));
        a_max = std::max(a_max, sp.performance.mu_a);
      }
      s_upper_ = std::isfinite(q2) ? q2 * (1.0 - problem_.margin) : std::max(10.0 * a_max, 1.0);
      for (const auto& sp : s.scenarios) s_start_.push_back(std::min(sp.performance.mu_a, s_upper_));
    }
  }
  if (epigraph_) {
    // The epigraph variable t needs a finite box: [0, 10 U(start)] comfortably holds the optimum.
    start_objective_ = s.objective;
    epigraph_upper_ = std::max(10.0 * s.objective, 1.0);
  }
}

std::vector<Scenario> DesignNlp::EffectiveScenarios() const {
  if (!problem_.scenarios.empty()) return problem_.scenarios;
  return {Scenario{"case", 1.0, {}}};
}

int DesignNlp::num_model_variables() const { return static_cast<int>(problem_.variables.size()); }

int DesignNlp::num_variables() const {
  return static_cast<int>(problem_.variables.size() + (pulse() ? scenarios_.size() : 0) + (epigraph_ ? 1 : 0));
}

int DesignNlp::PerScenario() const {
  return (std::isfinite(problem_.limits.intrusion) ? 1 : 0) +
         (pulse() ? 1 + static_cast<int>(pulse_times_.size()) : std::isfinite(problem_.limits.acceleration) ? 1 : 0) +
         (epigraph_ ? 1 : 0);
}

int DesignNlp::num_constraints() const { return PerScenario() * static_cast<int>(scenarios_.size()); }

void DesignNlp::Bounds(double* lower, double* upper) const {
  const auto n = problem_.variables.size();
  std::fill(lower, lower + n, 0.0);
  std::fill(upper, upper + n, 1.0);
  if (pulse())
    for (std::size_t k = 0; k < scenarios_.size(); ++k) {
      lower[SIndex(k)] = 0.0;
      upper[SIndex(k)] = s_upper_;
    }
  if (epigraph_) {
    lower[TIndex()] = 0.0;
    upper[TIndex()] = epigraph_upper_;
  }
}

std::vector<double> DesignNlp::StartDesign() const {
  std::vector<double> x;
  for (const auto& v : problem_.variables) x.push_back(std::clamp(base_.Number(v.key), v.lower, v.upper));
  return x;
}

void DesignNlp::SetStartPoint(const std::vector<double>& u) {
  UNDERRIDE_CHECK(u.empty() || u.size() == static_cast<std::size_t>(num_variables()), "start point of the wrong size");
  start_u_ = u;
}

void DesignNlp::StartPoint(double* u) const {
  if (!start_u_.empty()) {
    std::copy(start_u_.begin(), start_u_.end(), u);
    return;
  }
  const auto su = ToScaled(StartDesign());
  std::copy(su.begin(), su.end(), u);
  if (pulse())
    for (std::size_t k = 0; k < scenarios_.size(); ++k) u[SIndex(k)] = s_start_[k];
  if (epigraph_) u[TIndex()] = std::min(start_objective_ * 1.01, epigraph_upper_);
}

std::string DesignNlp::VariableName(int i) const {
  const auto ii = static_cast<std::size_t>(i);
  if (ii < problem_.variables.size()) return problem_.variables[ii].key;
  if (epigraph_ && ii == TIndex()) return "epigraph_t";
  return "pulse_bound_s:" + scenarios_[ii - problem_.variables.size()].name;
}

std::string DesignNlp::ConstraintName(int j) const {
  std::vector<std::string> per;
  if (std::isfinite(problem_.limits.intrusion)) per.emplace_back("mu_d<=q1");
  if (pulse()) {
    per.emplace_back("mu_a<=s+margin/2");
    for (double t : pulse_times_) per.emplace_back("mu_a(" + std::to_string(t) + " s)<=s");
  } else if (std::isfinite(problem_.limits.acceleration)) {
    per.emplace_back("mu_a<=q2");
  }
  if (epigraph_) per.emplace_back("U<=t");
  const auto k = per.size();
  const auto jj = static_cast<std::size_t>(j);
  return scenarios_[jj / k].name + ":" + per[jj % k];
}

std::vector<double> DesignNlp::ToPhysical(const double* u) const {
  std::vector<double> x(problem_.variables.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto& v = problem_.variables[i];
    x[i] = v.lower + std::clamp(u[i], 0.0, 1.0) * (v.upper - v.lower);
  }
  return x;
}

std::vector<double> DesignNlp::ToScaled(const std::vector<double>& x) const {
  std::vector<double> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto& v = problem_.variables[i];
    u[i] = (x[i] - v.lower) / (v.upper - v.lower);
  }
  return u;
}

DesignPoint DesignNlp::EvaluateDesign(const std::vector<double>& x) const { return EvaluatePoint(x, false); }

DesignPoint DesignNlp::EvaluatePoint(const std::vector<double>& x, bool trace) const {
  UNDERRIDE_CHECK(x.size() == problem_.variables.size(), "design vector of the wrong size");
  DesignPoint d;
  d.x = x;
  CaseValues design = base_;
  for (std::size_t i = 0; i < x.size(); ++i)
    SetCaseNumber(design, problem_.variables[i].key, x[i], "<design variable>");
  double wsum = 0.0, usum = 0.0, umax = -std::numeric_limits<double>::infinity();
  d.mu_d = d.mu_a = 0.0;
  d.mu_e = std::numeric_limits<double>::infinity();
  const auto& q = problem_.limits;
  for (const auto& s : scenarios_) {
    CaseValues v = design;
    for (const auto& [k, val] : s.settings) SetCaseNumber(v, k, val, "<scenario " + s.name + ">");
    ScenarioPerformance sp;
    sp.name = s.name;
    sp.weight = s.weight;
    sp.performance = trace ? model_.EvaluateWithTrace(v, pulse_times_) : model_.Evaluate(v);
    sp.objective = ScenarioObjective(problem_.weights, sp.performance);
    wsum += s.weight;
    usum += s.weight * sp.objective;
    umax = std::max(umax, sp.objective);
    d.mu_d = std::max(d.mu_d, sp.performance.mu_d);
    d.mu_a = std::max(d.mu_a, sp.performance.mu_a);
    d.mu_e = std::min(d.mu_e, sp.performance.mu_e);
    if (std::isfinite(q.intrusion)) d.constraints.push_back(sp.performance.mu_d / q.intrusion - 1.0);
    if (std::isfinite(q.acceleration)) d.constraints.push_back(sp.performance.mu_a / q.acceleration - 1.0);
    d.scenarios.push_back(std::move(sp));
  }
  d.objective = problem_.aggregate == Aggregate::kWorstCase ? umax : usum / wsum;
  d.max_violation = MaxViolation(d.constraints);
  d.feasible = d.max_violation <= 1e-6;
  return d;
}

bool DesignNlp::DoEvaluate(const double* u, double* f, double* g) {
  DesignPoint d;
  try {
    d = EvaluatePoint(ToPhysical(u), pulse());
  } catch (const SolverError&) {
    return false;  // CVODE failed at this design: the backend backs off
  }
  // μ/q − 1 → μ/(q(1 − margin)) − 1: the solvers aim inside the limits by the margin (with the
  // pulse bound s ≤ q₂(1 − margin) by its box).
  const double shrink = 1.0 - problem_.margin;
  const auto& q = problem_.limits;
  const auto& w = problem_.weights;
  double wsum = 0.0, usum = 0.0;
  std::vector<double> uk(scenarios_.size());
  std::size_t j = 0;
  for (std::size_t k = 0; k < d.scenarios.size(); ++k) {
    const Performance& p = d.scenarios[k].performance;
    if (std::isfinite(q.intrusion)) g[j++] = p.mu_d / (q.intrusion * shrink) - 1.0;
    if (pulse()) {
      const double sk = u[SIndex(k)];
      const double ref = a_ref_[k];
      g[j++] = (p.mu_a - sk) / ref - 0.5 * problem_.margin;
      UNDERRIDE_CHECK(p.mu_a_trace.size() == pulse_times_.size(), "pulse trace of the wrong size");
      for (double m : p.mu_a_trace) g[j++] = (m - sk) / ref;
      // Uₛ with s in place of the maximum.
      uk[k] = d.scenarios[k].objective + w.acceleration * (sk - p.mu_a);
    } else {
      if (std::isfinite(q.acceleration)) g[j++] = p.mu_a / (q.acceleration * shrink) - 1.0;
      uk[k] = d.scenarios[k].objective;
    }
    wsum += d.scenarios[k].weight;
    usum += d.scenarios[k].weight * uk[k];
    // Uₛ − t ≤ 0, normalised by the start's objective so that it is O(1) like the others.
    if (epigraph_) g[j++] = (uk[k] - u[TIndex()]) / std::max(start_objective_, 1e-9);
  }
  UNDERRIDE_CHECK(j == static_cast<std::size_t>(num_constraints()), "constraint count mismatch");
  *f = epigraph_ ? u[TIndex()] : usum / wsum;
  return true;
}

void DesignNlp::AuxiliaryDerivatives(const double*, double* grad_f, double* jac_g) const {
  const auto n = static_cast<std::size_t>(num_variables());
  const auto per = static_cast<std::size_t>(PerScenario());
  double wsum = 0.0;
  for (const auto& s : scenarios_) wsum += s.weight;
  for (std::size_t col = problem_.variables.size(); col < n; ++col) {
    grad_f[col] = 0.0;
    for (std::size_t r = 0; r < per * scenarios_.size(); ++r) jac_g[r * n + col] = 0.0;
  }
  const double norm = 1.0 / std::max(start_objective_, 1e-9);
  for (std::size_t k = 0; k < scenarios_.size(); ++k) {
    std::size_t r = k * per + (std::isfinite(problem_.limits.intrusion) ? 1 : 0);
    if (pulse()) {
      const std::size_t c = SIndex(k);
      for (std::size_t i = 0; i <= pulse_times_.size(); ++i) jac_g[(r + i) * n + c] = -1.0 / a_ref_[k];
      r += 1 + pulse_times_.size();
      if (epigraph_) {
        jac_g[r * n + c] = problem_.weights.acceleration * norm;
      } else {
        grad_f[c] = problem_.weights.acceleration * scenarios_[k].weight / wsum;
      }
    } else if (std::isfinite(problem_.limits.acceleration)) {
      r += 1;
    }
    if (epigraph_) jac_g[r * n + TIndex()] = -norm;
  }
  if (epigraph_) grad_f[TIndex()] = 1.0;
}

namespace {

/// Phase I (from an infeasible start) and the solve, from the NLP's current start.
SolverResult SolveWithPhaseOne(DesignNlp& nlp, const SolverInterface& solver, const SolverOptions& options) {
  SolverResult phase1;
  bool did_phase1 = false;
  {
    FeasibilityNlp fnlp(nlp);
    if (fnlp.start_violation() > 0.0) {
      SolverOptions o1 = options;
      o1.stop_objective = -kPhaseOneDepth;
      o1.max_iterations = std::min(o1.max_iterations, kPhaseOneIterations);
      phase1 = solver.Solve(fnlp, o1);
      did_phase1 = true;
      // Start the solve from phase I's point: feasible (τ ≤ 0) or the least infeasible found.
      phase1.u.pop_back();
      nlp.SetStartPoint(phase1.u);
    }
  }
  SolverResult r = solver.Solve(nlp, options);
  if (did_phase1) {
    r.evaluations += phase1.evaluations;
    r.iterations += phase1.iterations;
    r.wall_time_s += phase1.wall_time_s;
    char buf[96];
    std::snprintf(buf, sizeof buf, "phase I %s (worst constraint %.3g), ", ToString(phase1.status).c_str(),
                  phase1.objective);
    r.backend_status = buf + r.backend_status;
  }
  return r;
}

}  // namespace

DesignResult OptimizeDesign(const DesignProblem& problem, const CaseValues& base,
                            const Evaluator& model, const std::string& solver_name,
                            const SolverOptions& options, const std::vector<double>& x0) {
  const auto solver = MakeSolver(solver_name);
  CaseValues start_case = base;
  if (!x0.empty()) {
    if (x0.size() != problem.variables.size())
      throw InputError(InputError::Detail{{"optimise", 0}, "start", "wrong number of start values",
                                          std::to_string(x0.size()),
                                          std::to_string(problem.variables.size()) + " (one per variable)", ""});
    for (std::size_t i = 0; i < x0.size(); ++i)
      SetCaseNumber(start_case, problem.variables[i].key, x0[i], "<start>");
  }
  DesignNlp nlp(problem, start_case, model);
  DesignResult r;
  for (const auto& v : problem.variables) r.names.push_back(v.key);
  r.start = nlp.EvaluateDesign(nlp.StartDesign());
  // Finite-difference Jacobians carry errors of ~5e-4 relative (nlp_problem.hpp), so SQP and
  // interior-point iterates meet linearised constraints only to ~1e-4: asking for 1e-6 leaves them
  // circling the boundary. The margin (the solvers see q (1 − margin)) absorbs a quarter of
  // itself as tolerance, and the design still meets q.
  SolverOptions o = options;
  o.constraint_tolerance = std::max(o.constraint_tolerance, 0.25 * problem.margin);
  r.solver = SolveWithPhaseOne(nlp, *solver, o);
  r.optimum = nlp.EvaluateDesign(nlp.ToPhysical(r.solver.u.data()));
  // Restarts after an infeasible end, from the start moved further inside the box.
  std::vector<double> u_start(static_cast<std::size_t>(nlp.num_variables())), lo(u_start.size()), hi(u_start.size());
  nlp.SetStartPoint({});
  nlp.StartPoint(u_start.data());
  nlp.Bounds(lo.data(), hi.data());
  for (int k = 1; k <= options.restarts && !r.optimum.feasible; ++k) {
    const double push = 0.2 + 0.3 * k / options.restarts;
    nlp.SetStartPoint(PushInside(u_start, lo, hi, push));
    SolverResult again = SolveWithPhaseOne(nlp, *solver, o);
    DesignPoint d = nlp.EvaluateDesign(nlp.ToPhysical(again.u.data()));
    again.evaluations += r.solver.evaluations;
    again.iterations += r.solver.iterations;
    again.wall_time_s += r.solver.wall_time_s;
    char buf[64];
    std::snprintf(buf, sizeof buf, "restart %d (start pushed %.2f inside): ", k, push);
    again.backend_status = buf + again.backend_status;
    if (d.feasible || d.max_violation < r.optimum.max_violation) {
      r.solver = std::move(again);
      r.optimum = std::move(d);
    } else {
      r.solver.evaluations = again.evaluations;
      r.solver.iterations = again.iterations;
      r.solver.wall_time_s = again.wall_time_s;
    }
  }
  // The solver judged feasibility against the tightened limits; the design is judged against q.
  if (r.solver.status == SolverStatus::kInfeasible && r.optimum.feasible) {
    r.solver.status = SolverStatus::kAcceptable;
    r.solver.backend_status += " (within the constraint margin: meets q)";
  }
  if (!r.optimum.feasible && (r.solver.status == SolverStatus::kSolved || r.solver.status == SolverStatus::kAcceptable))
    r.solver.status = SolverStatus::kInfeasible;
  return r;
}

std::vector<ParetoPoint> SweepPareto(const std::vector<DesignVariable>& variables,
                                     const std::vector<double>& epsilons, const CaseValues& base,
                                     const Evaluator& model, const std::string& solver_name,
                                     const SolverOptions& options,
                                     const std::function<void(const ParetoPoint&)>& on_point) {
  if (epsilons.empty())
    throw InputError(InputError::Detail{{"pareto", 0}, "epsilons", "no intrusion limits", "", "one or more values > 0", ""});
  DesignProblem p;
  p.variables = variables;
  p.weights = {0.0, 1.0, 0.0};
  p.limits = {1.0, std::numeric_limits<double>::infinity()};
  std::vector<ParetoPoint> out;
  std::vector<double> warm;
  for (double eps : epsilons) {
    if (!(eps > 0.0) || !std::isfinite(eps))
      throw InputError(InputError::Detail{{"pareto", 0}, "epsilon", "invalid intrusion limit",
                                          std::to_string(eps), "a value > 0 (mu_d = x_max / L)", ""});
    p.limits.intrusion = eps;
    ParetoPoint pt;
    pt.epsilon = eps;
    pt.result = OptimizeDesign(p, base, model, solver_name, options);
    if (!warm.empty()) {
      DesignResult w = OptimizeDesign(p, base, model, solver_name, options, warm);
      const bool wf = w.optimum.feasible, cf = pt.result.optimum.feasible;
      if ((wf && !cf) || (wf == cf && w.optimum.objective < pt.result.optimum.objective)) {
        w.start = pt.result.start;
        w.solver.evaluations += pt.result.solver.evaluations;
        w.solver.wall_time_s += pt.result.solver.wall_time_s;
        pt.result = std::move(w);
      }
    }
    if (pt.result.optimum.feasible) warm = pt.result.optimum.x;
    if (on_point) on_point(pt);
    out.push_back(std::move(pt));
  }
  return out;
}

}  // namespace underride::optim
