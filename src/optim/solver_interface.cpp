#include "underride/optim/solver_interface.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "underride/common/case_values.hpp"
#include "underride/common/error.hpp"
#include "underride/optim/ipopt_solver.hpp"
#include "underride/optim/nlopt_solver.hpp"

namespace underride::optim {

std::string ToString(SolverStatus s) {
  switch (s) {
    case SolverStatus::kSolved: return "solved";
    case SolverStatus::kAcceptable: return "acceptable";
    case SolverStatus::kMaxIterations: return "max_iterations";
    case SolverStatus::kInfeasible: return "infeasible";
    case SolverStatus::kFailed: return "failed";
  }
  return "failed";
}

double MaxViolation(const std::vector<double>& g) {
  double v = 0.0;
  for (double x : g) v = std::max(v, x);
  return v;
}

SolverResult SolverInterface::Solve(NlpProblem& problem, const SolverOptions& options) const {
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  UNDERRIDE_CHECK(n > 0, "an NLP without variables");
  UNDERRIDE_CHECK(m >= 0, "negative constraint count");
  const auto bad = [&](const std::string& key, const std::string& given, const std::string& expected) {
    return InputError(InputError::Detail{{"solver " + name(), 0}, key, "invalid solver option", given,
                                         expected, ""});
  };
  if (options.max_iterations < 1) throw bad("max_iterations", std::to_string(options.max_iterations), ">= 1");
  if (options.max_evaluations < 1) throw bad("max_evaluations", std::to_string(options.max_evaluations), ">= 1");
  if (!(options.tolerance > 0.0)) throw bad("tolerance", std::to_string(options.tolerance), "> 0");
  if (!(options.constraint_tolerance > 0.0))
    throw bad("constraint_tolerance", std::to_string(options.constraint_tolerance), "> 0");
  if (options.starts < 1) throw bad("starts", std::to_string(options.starts), ">= 1");
  if (options.stall_iterations < 0)
    throw bad("stall_iterations", std::to_string(options.stall_iterations), ">= 0 (0 = off)");
  if (options.restarts < 0) throw bad("restarts", std::to_string(options.restarts), ">= 0");


  const auto nn = static_cast<std::size_t>(n);
  std::vector<double> lo(nn), hi(nn), u0(nn);
  problem.Bounds(lo.data(), hi.data());
  problem.StartPoint(u0.data());
  for (std::size_t i = 0; i < nn; ++i) {
    if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]) || lo[i] > hi[i])
      throw InputError(InputError::Detail{{"solver " + name(), 0}, problem.VariableName(static_cast<int>(i)),
                                          "invalid bounds", std::to_string(lo[i]) + ", " + std::to_string(hi[i]),
                                          "finite lower <= upper", ""});
    u0[i] = std::clamp(u0[i], lo[i], hi[i]);
  }
  {
    double f = 0.0;
    std::vector<double> g(static_cast<std::size_t>(m));
    if (!problem.Evaluate(u0.data(), &f, g.data()))
      throw SolverError("optimisation: the model cannot be evaluated at the start point");
  }
  const long evals0 = problem.evaluations();
  const auto t0 = std::chrono::steady_clock::now();
  SolverResult r = DoSolve(problem, u0, options);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.backend = name();
  UNDERRIDE_CHECK(r.u.size() == nn, "backend returned a solution of the wrong size");
  // Re-evaluate at the returned point so that every backend reports the same quantities.
  r.constraints.assign(static_cast<std::size_t>(m), 0.0);
  if (!problem.Evaluate(r.u.data(), &r.objective, r.constraints.data())) r.status = SolverStatus::kFailed;
  r.max_violation = MaxViolation(r.constraints);
  r.evaluations = problem.evaluations() - evals0;
  if ((r.status == SolverStatus::kSolved || r.status == SolverStatus::kAcceptable) &&
      r.max_violation > options.constraint_tolerance * 10.0)
    r.status = SolverStatus::kInfeasible;
  return r;
}

std::vector<double> PushInside(const std::vector<double>& u, const std::vector<double>& lower,
                               const std::vector<double>& upper, double push) {
  std::vector<double> out(u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double range = upper[i] - lower[i];
    if (!(range > 0.0)) continue;
    const double pl = std::min(push * std::max(1.0, std::abs(lower[i])), push * range);
    const double pu = std::min(push * std::max(1.0, std::abs(upper[i])), push * range);
    out[i] = std::clamp(out[i], lower[i] + pl, upper[i] - pu);
  }
  return out;
}

std::vector<std::string> SolverNames() {
  return {"ipopt", "nlopt_cobyla", "nlopt_isres", "nlopt_multistart", "nlopt_slsqp"};
}

std::string SolverDescription(const std::string& n) {
  if (n == "ipopt") return "Ipopt interior point, finite-difference gradients, L-BFGS Hessian (default)";
  if (n == "nlopt_cobyla") return "NLopt COBYLA, derivative-free linear approximations";
  if (n == "nlopt_isres") return "NLopt ISRES, global evolutionary search with constraints (slow)";
  if (n == "nlopt_multistart")
    return "SLSQP from the start and seeded Latin-hypercube points; best feasible optimum";
  if (n == "nlopt_slsqp") return "NLopt SLSQP, sequential quadratic programming (the thesis's NCONF family)";
  return "";
}

std::unique_ptr<SolverInterface> MakeSolver(const std::string& n) {
  if (n == "ipopt") return std::make_unique<IpoptSolver>();
  if (n == "nlopt_cobyla") return std::make_unique<NloptSolver>(NloptMethod::kCobyla);
  if (n == "nlopt_isres") return std::make_unique<NloptSolver>(NloptMethod::kIsres);
  if (n == "nlopt_multistart") return std::make_unique<NloptSolver>(NloptMethod::kMultistart);
  if (n == "nlopt_slsqp") return std::make_unique<NloptSolver>(NloptMethod::kSlsqp);
  std::string known;
  for (const auto& s : SolverNames()) known += (known.empty() ? "" : ", ") + s;
  std::string nearest = SolverNames().front();
  for (const auto& s : SolverNames())
    if (EditDistance(s, n) < EditDistance(nearest, n)) nearest = s;
  throw InputError(InputError::Detail{{"--solver", 0}, "solver", "unknown optimisation solver",
                                      "'" + n + "'", "one of: " + known, "did you mean '" + nearest + "'?"});
}

}  // namespace underride::optim
