#pragma once
/// @file solver_interface.hpp
/// One interface for every optimisation backend (Drake's solvers/ pattern, STYLE.md §2): the
/// public Solve() validates the problem and the options, then calls the backend's private
/// DoSolve(). Backends are chosen by name from one sorted registry (MakeSolver).
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "underride/optim/nlp_problem.hpp"

namespace underride::optim {

enum class SolverStatus {
  kSolved,         ///< converged to the requested tolerance, constraints satisfied
  kAcceptable,     ///< stopped at a feasible point without full convergence (backend's word)
  kMaxIterations,  ///< iteration or evaluation budget spent
  kInfeasible,     ///< no point met the constraints
  kFailed,         ///< the backend or the model failed
};
std::string ToString(SolverStatus s);

/// Progress of a long run: iteration, objective, largest constraint violation.
using ProgressFn = std::function<void(int iteration, double objective, double violation)>;

struct SolverOptions {
  int max_iterations{200};
  long max_evaluations{20000};     ///< model evaluations (gradient runs included)
  double tolerance{1e-6};          ///< optimality / relative objective change
  double constraint_tolerance{1e-6};  ///< g_j ≤ tol counts as satisfied (scaled constraints)
  int starts{8};                   ///< multistart: number of local solves
  unsigned seed{12345};            ///< multistart / global: seeded RNG
  /// Ipopt: stop (status acceptable) once the best feasible objective has not improved by 1e-5
  /// (relative) for this many iterations; 0 = off (run to convergence or max_iterations).
  int stall_iterations{25};
  /// Stop (status solved) as soon as a point meeting the constraints has f ≤ this (phase I:
  /// "feasible with a margin" is all it needs); −∞ = off.
  double stop_objective{-std::numeric_limits<double>::infinity()};
  /// OptimizeDesign: after an infeasible end, up to this many restarts from the start pushed
  /// inside the box (PushInside with 0.2 + 0.3 k / restarts, k = 1 …; the last is the box centre).
  int restarts{2};
  ProgressFn progress{};
};

struct SolverResult {
  SolverStatus status{SolverStatus::kFailed};
  std::vector<double> u;            ///< solution in the NLP's (scaled) variables
  double objective{0.0};
  std::vector<double> constraints;  ///< g(u), ≤ 0 when satisfied
  double max_violation{0.0};        ///< max(0, max_j g_j)
  int iterations{0};
  long evaluations{0};              ///< model evaluations by this solve
  double wall_time_s{0.0};
  std::string backend;              ///< registry name
  std::string backend_status;       ///< the backend's own status text
};

class SolverInterface {
 public:
  virtual ~SolverInterface() = default;
  /// Validates (sizes, finite bounds with lower ≤ upper, start inside the bounds — clipped —,
  /// options) and solves. Model failures at single points are the backend's business; a failure
  /// to evaluate the start point throws SolverError.
  SolverResult Solve(NlpProblem& problem, const SolverOptions& options) const;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Whether the backend uses the gradient (a derivative-free one never calls Gradient()).
  [[nodiscard]] virtual bool uses_gradients() const = 0;

 private:
  virtual SolverResult DoSolve(NlpProblem& problem, const std::vector<double>& u0,
                               const SolverOptions& options) const = 0;
};

/// Registry, sorted by name: ipopt, nlopt_cobyla, nlopt_isres, nlopt_multistart, nlopt_slsqp.
std::vector<std::string> SolverNames();
/// One-line description of a registered solver.
std::string SolverDescription(const std::string& name);
/// The named backend; an unknown name throws InputError listing the known ones.
std::unique_ptr<SolverInterface> MakeSolver(const std::string& name);
/// The default backend ("ipopt").
inline const char* DefaultSolverName() { return "ipopt"; }

/// Largest constraint violation max(0, max_j g_j).
double MaxViolation(const std::vector<double>& g);

/// Moves u inside [lower, upper] by p_i = min(push·max(1, |bound|), push·(upper − lower)) from
/// each bound (Ipopt's initial-point projection with bound_push = bound_frac = push).
std::vector<double> PushInside(const std::vector<double>& u, const std::vector<double>& lower,
                               const std::vector<double>& upper, double push);

}  // namespace underride::optim
