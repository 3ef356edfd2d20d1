#include "underride/optim/nlopt_solver.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "underride/common/error.hpp"

namespace underride::optim {
namespace {

/// Callback state shared by the objective and the constraint functions of one NLopt run.
struct Context {
  NlpProblem* p{nullptr};
  const SolverOptions* o{nullptr};
  nlopt::opt* opt{nullptr};
  long evals0{0};
  int calls{0};
  std::vector<double> g, grad, jac;
  std::vector<double> best_u;  ///< best feasible point seen (NLopt returns its own best, too)
  double best_f{0.0};
  bool failed_point{false};
  bool reached_stop{false};  ///< a feasible point with f <= options.stop_objective was found
  std::vector<double> last_x;  ///< the last point the objective was evaluated at
  double last_violation{0.0};
};

constexpr double kFailedValue = 1e10;  // objective and constraint value where the model fails

bool EvalAt(Context& c, const double* x) {
  double f = 0.0;
  const bool ok = c.p->Evaluate(x, &f, c.g.data());
  if (ok && MaxViolation(c.g) <= c.o->constraint_tolerance && (c.best_u.empty() || f < c.best_f)) {
    c.best_u.assign(x, x + c.p->num_variables());
    c.best_f = f;
    if (f <= c.o->stop_objective) {
      c.reached_stop = true;
      c.opt->force_stop();
    }
  }
  return ok;
}

double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  if (c.p->evaluations() - c.evals0 >= c.o->max_evaluations) c.opt->force_stop();
  double f = 0.0;
  if (!c.p->Evaluate(x, &f, c.g.data())) {
    c.failed_point = true;
    if (grad != nullptr) std::fill(grad, grad + n, 0.0);
    return kFailedValue;
  }
  (void)EvalAt(c, x);
  c.last_x.assign(x, x + n);
  c.last_violation = MaxViolation(c.g);
  ++c.calls;
  if (c.o->progress) c.o->progress(c.calls, f, MaxViolation(c.g));
  if (grad != nullptr) {
    if (!c.p->Gradient(x, c.grad.data(), c.jac.data())) {
      std::fill(grad, grad + n, 0.0);
      return f;
    }
    std::copy(c.grad.begin(), c.grad.end(), grad);
  }
  return f;
}

void Constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  if (!EvalAt(c, x)) {
    std::fill(result, result + m, kFailedValue);
    if (grad != nullptr) std::fill(grad, grad + m * n, 0.0);
    return;
  }
  std::copy(c.g.begin(), c.g.end(), result);
  if (grad != nullptr) {
    if (!c.p->Gradient(x, c.grad.data(), c.jac.data())) {
      std::fill(grad, grad + m * n, 0.0);
      return;
    }
    std::copy(c.jac.begin(), c.jac.end(), grad);
  }
}

struct LocalRun {
  std::vector<double> u;
  std::vector<double> last_u;  ///< NLopt's own final point (u may be the best feasible instead)
  double last_violation{0.0};
  double f{0.0};
  double violation{0.0};
  nlopt::result code{nlopt::FAILURE};
  std::string text;
  int calls{0};
};

LocalRun RunOne(nlopt::algorithm alg, NlpProblem& p, const std::vector<double>& u0,
                const SolverOptions& o, long eval_budget) {
  const int n = p.num_variables();
  const int m = p.num_constraints();
  const auto nn = static_cast<std::size_t>(n);
  std::vector<double> lo(nn), hi(nn);
  p.Bounds(lo.data(), hi.data());
  nlopt::opt opt(alg, static_cast<unsigned>(n));
  Context c;
  c.p = &p;
  c.o = &o;
  c.opt = &opt;
  c.evals0 = p.evaluations();
  c.g.resize(static_cast<std::size_t>(m));
  c.grad.resize(nn);
  c.jac.resize(nn * static_cast<std::size_t>(m));
  SolverOptions budget = o;
  budget.max_evaluations = eval_budget;
  c.o = &budget;
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(&Objective, &c);
  if (m > 0)
    opt.add_inequality_mconstraint(&Constraints, &c,
                                   std::vector<double>(static_cast<std::size_t>(m), o.constraint_tolerance));
  opt.set_ftol_rel(o.tolerance);
  opt.set_xtol_rel(o.tolerance);
  if (alg == nlopt::LD_SLSQP) {
    opt.set_maxeval(2 * o.max_iterations);
  } else if (alg == nlopt::LN_COBYLA) {
    opt.set_maxeval(static_cast<int>(std::min<long>(eval_budget, 4000)));
    std::vector<double> step(nn);
    for (std::size_t i = 0; i < nn; ++i) step[i] = 0.1 * (hi[i] - lo[i]);
    opt.set_initial_step(step);
  } else {
    opt.set_maxeval(static_cast<int>(std::min<long>(eval_budget, 20000)));
    opt.set_population(static_cast<unsigned>(20 * (n + 1)));
    nlopt::srand(o.seed);
  }
  LocalRun run;
  run.u = u0;
  double f = 0.0;
  try {
    run.code = opt.optimize(run.u, f);
    run.text = "NLopt result " + std::to_string(static_cast<int>(run.code));
  } catch (const nlopt::forced_stop&) {
    run.code = c.reached_stop ? nlopt::STOPVAL_REACHED : nlopt::FORCED_STOP;
    run.text = c.reached_stop ? "NLopt stopped: objective target reached" : "NLopt forced stop (evaluation budget)";
  } catch (const nlopt::roundoff_limited&) {
    run.code = nlopt::ROUNDOFF_LIMITED;
    run.text = "NLopt roundoff limited";
  } catch (const std::exception& e) {
    run.code = nlopt::FAILURE;
    run.text = std::string("NLopt failure: ") + e.what();
  }
  run.calls = c.calls;
  // Prefer the best feasible point seen by the callbacks when it beats the returned one.
  std::vector<double> g(static_cast<std::size_t>(m));
  const bool ok = p.Evaluate(run.u.data(), &run.f, g.data());
  run.violation = ok ? MaxViolation(g) : kFailedValue;
  // NLopt returns its own best feasible point; a continuation needs the last iterate.
  run.last_u = c.last_x.empty() ? run.u : c.last_x;
  run.last_violation = c.last_x.empty() ? run.violation : c.last_violation;
  if (!c.best_u.empty() && (!ok || run.violation > o.constraint_tolerance || c.best_f < run.f)) {
    run.u = c.best_u;
    run.f = c.best_f;
    run.violation = 0.0;
  }
  return run;
}

/// NLopt's SLSQP applies its ftol/xtol stopping tests whether or not the iterate is feasible:
/// a step onto a bound that leaves f unchanged ends the run infeasible (phase I's τ at its lower
/// bound does this in one step). Such an end is continued from NLopt's final point, up to 4
/// times while the violation keeps falling.
LocalRun RunSlsqp(NlpProblem& p, const std::vector<double>& u0, const SolverOptions& o, long eval_budget) {
  const long evals0 = p.evaluations();
  LocalRun run = RunOne(nlopt::LD_SLSQP, p, u0, o, eval_budget);
  std::vector<double> from = run.last_u;
  double from_violation = run.last_violation;
  for (int k = 0; k < 4 && from_violation > o.constraint_tolerance; ++k) {
    const bool stopped_by_tolerance = run.code == nlopt::FTOL_REACHED || run.code == nlopt::XTOL_REACHED ||
                                      run.code == nlopt::ROUNDOFF_LIMITED;
    const long left = eval_budget - (p.evaluations() - evals0);
    if (!stopped_by_tolerance || left <= 0) break;
    LocalRun again = RunOne(nlopt::LD_SLSQP, p, from, o, left);
    const bool progress = again.last_violation < 0.9 * from_violation;
    from = again.last_u;
    from_violation = again.last_violation;
    const bool run_feasible = run.violation <= o.constraint_tolerance;
    const bool again_feasible = again.violation <= o.constraint_tolerance;
    const bool better = (again_feasible && !run_feasible) || (again_feasible == run_feasible && again_feasible && again.f < run.f) ||
                        (!again_feasible && !run_feasible && again.violation < run.violation);
    again.calls += run.calls;
    if (better) {
      again.text += " (continued " + std::to_string(k + 1) + "x after an infeasible stop)";
      run = std::move(again);
    } else {
      run.calls = again.calls;
      run.code = again.code;
    }
    if (!progress) break;
  }
  return run;
}

SolverStatus StatusOf(const LocalRun& r, const SolverOptions& o, bool budget_is_normal_end) {
  const bool feasible = r.violation <= o.constraint_tolerance;
  // ISRES has no convergence test: spending its budget is how it ends.
  if (budget_is_normal_end && r.code == nlopt::MAXEVAL_REACHED)
    return feasible ? SolverStatus::kAcceptable : SolverStatus::kInfeasible;
  switch (r.code) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return feasible ? SolverStatus::kSolved : SolverStatus::kInfeasible;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED:
    case nlopt::FORCED_STOP: return SolverStatus::kMaxIterations;
    case nlopt::ROUNDOFF_LIMITED: return feasible ? SolverStatus::kAcceptable : SolverStatus::kInfeasible;
    default: return feasible ? SolverStatus::kAcceptable : SolverStatus::kFailed;
  }
}

}  // namespace

std::string NloptSolver::name() const {
  switch (method_) {
    case NloptMethod::kSlsqp: return "nlopt_slsqp";
    case NloptMethod::kCobyla: return "nlopt_cobyla";
    case NloptMethod::kIsres: return "nlopt_isres";
    case NloptMethod::kMultistart: return "nlopt_multistart";
  }
  return "nlopt";
}

SolverResult NloptSolver::DoSolve(NlpProblem& problem, const std::vector<double>& u0,
                                  const SolverOptions& options) const {
  SolverResult r;
  if (method_ != NloptMethod::kMultistart) {
    const nlopt::algorithm alg = method_ == NloptMethod::kSlsqp    ? nlopt::LD_SLSQP
                                 : method_ == NloptMethod::kCobyla ? nlopt::LN_COBYLA
                                                                   : nlopt::GN_ISRES;
    const LocalRun run = alg == nlopt::LD_SLSQP ? RunSlsqp(problem, u0, options, options.max_evaluations)
                                                : RunOne(alg, problem, u0, options, options.max_evaluations);
    r.u = run.u;
    r.status = StatusOf(run, options, method_ == NloptMethod::kIsres);
    r.backend_status = run.text;
    r.iterations = run.calls;
    return r;
  }
  // Multistart: SLSQP from u0 and from seeded Latin-hypercube points in the box.
  const int n = problem.num_variables();
  const auto nn = static_cast<std::size_t>(n);
  std::vector<double> lo(nn), hi(nn);
  problem.Bounds(lo.data(), hi.data());
  std::mt19937 rng(options.seed);
  const auto k = static_cast<std::size_t>(options.starts);
  std::vector<std::vector<double>> strata(nn, std::vector<double>(k));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t i = 0; i < nn; ++i) {
    std::vector<std::size_t> perm(k);
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    std::shuffle(perm.begin(), perm.end(), rng);
    for (std::size_t s = 0; s < k; ++s)
      strata[i][s] = lo[i] + (hi[i] - lo[i]) * (static_cast<double>(perm[s]) + unit(rng)) / static_cast<double>(k);
  }
  const long evals0 = problem.evaluations();
  LocalRun best;
  bool have = false;
  int feasible_runs = 0;
  for (std::size_t s = 0; s < k; ++s) {
    std::vector<double> local_start(nn);
    for (std::size_t i = 0; i < nn; ++i) local_start[i] = s == 0 ? u0[i] : strata[i][s];
    const long left = options.max_evaluations - (problem.evaluations() - evals0);
    if (left <= 0) break;
    const LocalRun run = RunSlsqp(problem, local_start, options, left);
    r.iterations += run.calls;
    const bool feas = run.violation <= options.constraint_tolerance;
    feasible_runs += feas ? 1 : 0;
    const bool best_feas = have && best.violation <= options.constraint_tolerance;
    const bool better = !have || (feas && !best_feas) || (feas && best_feas && run.f < best.f) ||
                        (!feas && !best_feas && run.violation < best.violation);
    if (better) {
      best = run;
      have = true;
    }
  }
  UNDERRIDE_CHECK(have, "multistart ran no local solve");
  r.u = best.u;
  r.status = best.violation <= options.constraint_tolerance ? SolverStatus::kSolved : SolverStatus::kInfeasible;
  r.backend_status = "best of " + std::to_string(k) + " SLSQP runs (" + std::to_string(feasible_runs) +
                     " feasible); " + best.text;
  return r;
}

}  // namespace underride::optim
