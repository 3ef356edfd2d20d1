#pragma once
/// @file design_optimizer.hpp
/// Turns a DesignProblem, a base case and an Evaluator into an NLP, solves it with a named
/// backend, and sweeps the ε-constraint Pareto front (thesis Fig 3.28).
///
/// NLP form (what the backends see): variables scaled to the unit box,
/// u_i = (x_i − lower_i)/(upper_i − lower_i); constraints normalised by their limits,
/// g = μ_d,s/q₁ − 1 ≤ 0 and μ_a,s/q₂ − 1 ≤ 0 for every scenario s (an infinite limit drops it);
/// for Aggregate::kWorstCase one more variable t (the epigraph) with Uₛ − t ≤ 0 and f = t.
///
/// The pulse: μ_a = maxₜ a(t)/(32 g) is a maximum over time, and the optima that press against
/// q₂ are minimax designs — the pulse is flattened until several local peaks are equal (the set-3
/// optimum has three within 0.4 %; the work-energy bound a ≥ v₁²/(2 x_max) leaves a sliver 1.4 %
/// wide above it). There the maximum is not differentiable: its gradient jumps from one peak's to
/// another's, so a finite-difference gradient of it sees one peak at a time (at the set-1
/// optimum the central-difference gradient of U, which contains α₂ μ_a, changes by 30-100 % with
/// the step), and SQP and interior-point steps lower one peak, raise another and zigzag to a
/// stall just over q₂. Each sample a(tᵢ) at a fixed time is smooth in the design (between
/// changes of the event sequence), so the NLP uses the standard minimax (epigraph) form: one
/// more variable s per scenario with
///   μ_a(tᵢ) ≤ s at problem.pulse_samples uniform times over [0, 1.5 t_c]
///   (t_c = the start design's longest first contact),   0 ≤ s ≤ q₂ (1 − margin),
/// and s in place of μ_a in the objective (α₂ s). Everything the solvers see is then smooth, and
/// the linearised constraints hold every peak at once. The maximum itself stays a constraint,
/// μ_a ≤ s + ½ margin·q₂, to catch a peak between samples or after the window; at a resolved
/// optimum it is inactive (≈ 2 ms sample spacing misses a peak of the flattened pulse by ≲ 2e-4
/// relative). s and the worst-case t are auxiliary variables: their derivatives are exact, not
/// differenced (FiniteDifferenceNlp::AuxiliaryDerivatives). Without a trace (a model that has
/// none, or pulse_samples = 0) μ_a enters as its maximum.
#include <functional>
#include <string>
#include <vector>

#include "underride/optim/design_problem.hpp"
#include "underride/optim/evaluator.hpp"
#include "underride/optim/nlp_problem.hpp"
#include "underride/optim/solver_interface.hpp"

namespace underride::optim {

/// Performance of one scenario at one design.
struct ScenarioPerformance {
  std::string name;
  double weight{1.0};
  double objective{0.0};  ///< Uₛ = α₁ μ_d + α₂ μ_a + α₃ / μ_e
  Performance performance;
};

/// A design and everything the problem says about it.
struct DesignPoint {
  std::vector<double> x;                  ///< physical values, one per variable
  double objective{0.0};                  ///< aggregated U (expected or worst case)
  double mu_d{0.0}, mu_a{0.0}, mu_e{0.0}; ///< worst over scenarios (max μ_d, max μ_a, min μ_e)
  std::vector<double> constraints;        ///< normalised, ≤ 0 when satisfied
  double max_violation{0.0};
  bool feasible{false};                   ///< max_violation ≤ 1e-6
  std::vector<ScenarioPerformance> scenarios;
};

/// The design problem as an NLP (see the file comment). Keeps the base case and the evaluator by
/// reference: both must outlive it.
class DesignNlp final : public FiniteDifferenceNlp {
 public:
  /// `fd` replaces problem.gradient (gradient checks).
  DesignNlp(const DesignProblem& problem, const CaseValues& base, const Evaluator& model,
            const FiniteDifferenceSettings* fd = nullptr);
  [[nodiscard]] int num_variables() const override;
  [[nodiscard]] int num_constraints() const override;
  void Bounds(double* lower, double* upper) const override;
  void StartPoint(double* u) const override;
  [[nodiscard]] std::string VariableName(int i) const override;
  [[nodiscard]] std::string ConstraintName(int j) const override;

  /// Physical design ↔ scaled variables (the auxiliary variables s, t are not part of x).
  [[nodiscard]] std::vector<double> ToPhysical(const double* u) const;
  [[nodiscard]] std::vector<double> ToScaled(const std::vector<double>& x) const;
  /// The starting design: the base case's values of the variables, clipped to the bounds.
  [[nodiscard]] std::vector<double> StartDesign() const;
  /// Runs every scenario at the physical design x.
  [[nodiscard]] DesignPoint EvaluateDesign(const std::vector<double>& x) const;
  [[nodiscard]] const DesignProblem& problem() const { return problem_; }
  /// Replaces the NLP start (all variables, scaled), e.g. by a phase-I point.
  void SetStartPoint(const std::vector<double>& u);

 private:
  bool DoEvaluate(const double* u, double* f, double* g) override;
  [[nodiscard]] int num_model_variables() const override;
  void AuxiliaryDerivatives(const double* u, double* grad_f, double* jac_g) const override;
  [[nodiscard]] std::vector<Scenario> EffectiveScenarios() const;
  /// The design's performance; with `trace`, every scenario's mu_a_trace at pulse_times_.
  [[nodiscard]] DesignPoint EvaluatePoint(const std::vector<double>& x, bool trace) const;
  [[nodiscard]] int PerScenario() const;
  [[nodiscard]] bool pulse() const { return !pulse_times_.empty(); }
  /// Index of scenario k's pulse bound s_k, and of t.
  [[nodiscard]] std::size_t SIndex(std::size_t k) const { return problem_.variables.size() + k; }
  [[nodiscard]] std::size_t TIndex() const { return problem_.variables.size() + (pulse() ? scenarios_.size() : 0); }
  const DesignProblem& problem_;
  const CaseValues& base_;
  const Evaluator& model_;
  std::vector<Scenario> scenarios_;
  bool epigraph_{false};
  double epigraph_upper_{1e3};
  double start_objective_{1.0};
  std::vector<double> pulse_times_;  ///< empty: μ_a by its maximum only
  std::vector<double> s_start_;      ///< start values of the pulse bounds s_k
  std::vector<double> a_ref_;        ///< per scenario: q₂, or (q₂ = ∞) the start's μ_a
  double s_upper_{1.0};              ///< upper bound of every s_k
  std::vector<double> start_u_;      ///< SetStartPoint (empty: from the base case)
};

/// Phase I stops at max_j g_j ≤ −kPhaseOneDepth (the constraints are normalised, μ/q − 1), or
/// after kPhaseOneIterations: it only has to deliver a start. (From the 'arbitrary' guard with
/// set 3, Ipopt's phase I nears τ ≈ +0.002 within 30 iterations and then circles there for 60
/// more; the solve from its 30-iteration point reaches the same optimum in half the runs.)
inline constexpr double kPhaseOneDepth = 1e-3;
inline constexpr int kPhaseOneIterations = 30;

struct DesignResult {
  SolverResult solver;
  DesignPoint start;
  DesignPoint optimum;
  std::vector<std::string> names;  ///< variable keys, in order
};

/// Validates, builds the NLP, solves it with `solver_name` and evaluates the start and the
/// optimum. `x0` (physical, one per variable) replaces the base case's values as the start.
/// An infeasible start first goes through phase I (FeasibilityNlp, same backend, stopped once the
/// worst constraint is kPhaseOneDepth inside its limit); the solve then starts there. A solve that
/// ends infeasible is restarted (options.restarts times) from the start pushed further into the
/// box (SolverOptions::interior_push); the first feasible result is kept, else the least
/// infeasible. The solvers work to the constraint tolerance max(options', margin/4) (the margin
/// keeps that inside q). The result's evaluations, iterations and wall time include all of it.
DesignResult OptimizeDesign(const DesignProblem& problem, const CaseValues& base,
                            const Evaluator& model, const std::string& solver_name,
                            const SolverOptions& options = {},
                            const std::vector<double>& x0 = {});

/// One point of the ε-constraint front: minimise μ_a subject to μ_d ≤ ε.
struct ParetoPoint {
  double epsilon{0.0};
  DesignResult result;
};

/// The ε-constraint sweep of peak acceleration against allowed intrusion (Fig 3.28): for each ε,
/// minimise μ_a (weights (0, 1, 0)) subject to μ_d ≤ ε (q₂ = ∞). Each solve starts from the
/// previous optimum (warm start) and from the base design; the better feasible one is kept.
std::vector<ParetoPoint> SweepPareto(const std::vector<DesignVariable>& variables,
                                     const std::vector<double>& epsilons, const CaseValues& base,
                                     const Evaluator& model, const std::string& solver_name,
                                     const SolverOptions& options = {},
                                     const std::function<void(const ParetoPoint&)>& on_point = {});

}  // namespace underride::optim
