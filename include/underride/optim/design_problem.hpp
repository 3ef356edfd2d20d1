#pragma once
/// @file design_problem.hpp
/// The guard design problem of thesis §2.6.2 (eq 2.41, MODEL.md §5) as a *description* only —
/// no solver inside (STYLE.md §2):
///
///   minimise  U(x) = α₁ μ_d + α₂ μ_a + α₃ / μ_e
///   subject to μ_d ≤ q₁,  μ_a ≤ q₂,   lower ≤ x ≤ upper,
///
/// with the design vector x chosen by case-key name (default: the thesis's nine,
/// {ξ_c, n_c, v_c, p, n_e, v_e, k₁₁, k₁₂, k_st}). μ_d = x_max / L, μ_a = a_max / (32 g),
/// μ_e = damper energy / initial KE (see impact/direct_impact.hpp).
///
/// Scenarios (speed, angle, yaw rate, friction ... — any numeric case keys) turn it into a robust
/// problem: the objective is the weighted mean of U over the scenarios (Aggregate::kExpected) or
/// its maximum (kWorstCase, solved in epigraph form); the constraints hold in every scenario.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "underride/common/case_values.hpp"
#include "underride/optim/nlp_problem.hpp"

namespace underride::optim {

/// One design variable: a numeric case key and its bounds (in the key's unit).
struct DesignVariable {
  std::string key;     ///< e.g. "damper.damping_ratio"
  double lower{0.0};
  double upper{1.0};
  std::string symbol;  ///< thesis symbol for tables ("xi_c"); may be empty
};

/// Weights of eq 2.41.
struct ObjectiveWeights {
  double intrusion{10.0};     ///< α₁ on μ_d
  double acceleration{1.0};   ///< α₂ on μ_a
  double energy{1.2};         ///< α₃ on 1/μ_e
};

/// Limits q₁ (μ_d ≤ q₁) and q₂ (μ_a ≤ q₂); +∞ drops the constraint.
struct ConstraintLimits {
  double intrusion{0.1};
  double acceleration{1.0};
};

/// One impact condition: numeric case keys set on top of the case (e.g. impact.speed_kmh = 30).
struct Scenario {
  std::string name;
  double weight{1.0};
  std::vector<std::pair<std::string, double>> settings;
};

enum class Aggregate {
  kExpected,   ///< Σ wₛ Uₛ / Σ wₛ
  kWorstCase,  ///< maxₛ Uₛ (epigraph: minimise t subject to Uₛ ≤ t)
};

struct DesignProblem {
  std::vector<DesignVariable> variables;
  ObjectiveWeights weights;
  ConstraintLimits limits;
  std::vector<Scenario> scenarios;  ///< empty = the case as given (one scenario, weight 1)
  Aggregate aggregate{Aggregate::kExpected};
  /// The solvers see the limits tightened to q (1 − margin), so that a solve that ends within its
  /// constraint tolerance on the kinked boundary (μ_a is a maximum over time) still meets q.
  /// Feasibility is always reported against q itself. 0 ≤ margin < 0.1.
  double margin{1e-3};
  /// μ_a ≤ q₂ as seen by the solvers: besides the maximum itself, the pulse μ_a(tᵢ) ≤ q₂ at this
  /// many uniformly spaced times over the first contact (design_optimizer.hpp says why); 0 = the
  /// maximum only. Needs a model with a trace (Evaluator::EvaluateWithTrace).
  int pulse_samples{120};
  /// The gradients (nlp_problem.hpp). Forward differences, h = 1e-4 of each range: at the set-1
  /// optimum their error against a Richardson-extrapolated reference (rtol 1e-12) is 8e-4 of
  /// |∇U| and 7e-4 of |∇μ_d| — the same as central differences' 5e-4 (the floor is set by the
  /// event structure, not by the step; rtol 1e-7…1e-9 gives the same), at half the model runs.
  FiniteDifferenceSettings gradient{1e-4, false};
};

/// The thesis's nine design variables. The thesis does not print its "limiting constants"; these
/// bounds enclose the parametric study of §3.4.2 (Figs 3.15–3.20) and all three printed optima
/// of Table 3.3, and were widened where our optima pressed against them:
///   ξ_c ∈ [0.1, 2], n_c ∈ [0, 1], v_c ∈ [0, 6] m/s, p ∈ [0.2, 3], n_e ∈ [0.1, 1],
///   v_e ∈ [−2, 0] m/s, k₁₁ ∈ [0.05, 10] MN/m, k₁₂ ∈ [0, 50] MN/m³, k_st ∈ [0, 10] MN/m.
std::vector<DesignVariable> DefaultDesignVariables();

/// A thesis constraint set with its weights (MODEL.md §5): index 1 → (0.1, 1.0), (10, 1, 1.2);
/// 2 → (0.15, 0.75), (6.67, 1.33, 1.2); 3 → (0.2, 0.5), (5, 2, 1.2).
struct ThesisConstraintSet {
  ConstraintLimits limits;
  ObjectiveWeights weights;
  /// Table 3.3's printed optimum as case-key values (n_c and n_e as MODEL.md §5 reads the row;
  /// v_e is not printed and is irrelevant with n_e = 1; the stop gap is not printed either).
  std::vector<std::pair<std::string, double>> printed_design;
  double printed_intrusion_m{0.0};
  double printed_accel_ms2{0.0};
  double printed_energy_pct{0.0};
};
ThesisConstraintSet GetThesisConstraintSet(int index);
/// The thesis set whose (q₁, q₂) equals the given limits (to 1e-9), or 0 if none.
int FindThesisConstraintSet(double q1, double q2);
/// Weights for arbitrary limits: the thesis set's weights when (q₁, q₂) is one of them, else
/// α₁ = 1/q₁, α₂ = 1/q₂, α₃ = 1.2 (each term ≈ 1 at the constraint, the thesis's rule, §2.6.2).
ObjectiveWeights DefaultWeights(double q1, double q2);

/// Checks names against `schema` (numeric keys, no duplicates), bounds (finite, lower < upper),
/// weights (finite, ≥ 0), limits (> 0) and scenarios (weights > 0, known numeric keys).
/// Throws InputError naming the offending entry.
void ValidateDesignProblem(const DesignProblem& p, const Schema& schema);

/// Reads scenarios from TOML:
///   aggregate = "expected"            # or "worst_case"
///   [scenarios.s30]
///   weight = 0.25
///   impact.speed_kmh = 30
/// Every key except `weight` is a numeric case key of `schema`. Errors cite file:line.
struct ScenarioSet {
  std::vector<Scenario> scenarios;
  Aggregate aggregate{Aggregate::kExpected};
  /// The solvers see the limits tightened to q (1 − margin), so that a solve that ends within its
  /// constraint tolerance on the kinked boundary (μ_a is a maximum over time) still meets q.
  /// Feasibility is always reported against q itself. 0 ≤ margin < 0.1.
  double margin{1e-3};
};
ScenarioSet LoadScenarios(const std::string& path, const Schema& schema);

/// Parses "key=lower:upper" (a design-variable or fit-parameter option); `origin` names it in
/// errors.
DesignVariable ParseVariableSpec(const std::string& spec, const std::string& origin);

/// Sets one numeric key, translating between the unit aliases the impact case accepts
/// (impact.speed ↔ impact.speed_kmh) so that a scenario speed never conflicts with the case's.
void SetCaseNumber(CaseValues& values, const std::string& key, double v, const std::string& origin);

}  // namespace underride::optim
