#pragma once
/// @file nlp_problem.hpp
/// What every optimisation backend sees: a smooth-ish nonlinear program in scaled variables,
///   minimise f(u)  subject to  g_j(u) ≤ 0,  lower ≤ u ≤ upper,
/// with dense gradients. FiniteDifferenceNlp supplies the gradients from function values.
///
/// Finite differences and the event structure: the impact outputs are computed with every
/// discontinuity (separation, re-impact, damper knees, stop engagement, the 45° limit) located as
/// a CVODE root, so between changes of the event *sequence* they are smooth in the parameters.
/// A step of h = 1e-4 of each variable's range is far larger than the root-location tolerance, so
/// a difference never resolves the integrator's internal stepping. Measured at the set-1 optimum
/// (docs/optimisation.md), the gradient error floor is ~5e-4 relative for central and forward
/// differences alike and does not move with rtol (1e-7 … 1e-9): it comes from the event structure
/// (one-sided differences at bounds, kinks where an event crosses a sample time), so the design
/// problem uses forward differences (DesignProblem::gradient; n runs per gradient); the default
/// here stays central (2n). Where a step would cross a bound the difference is one-sided (inside
/// the box: the model is never run outside the declared bounds). Across a change of event
/// sequence the functions have kinks; a central difference then returns the mean of the one-sided
/// slopes, a valid element of the generalised gradient. A maximum over time (μ_a) is kinked
/// wherever two peaks are equal — the design NLP therefore constrains samples of the pulse
/// instead (design_optimizer.hpp). CVODES forward sensitivities are not used: they would need the
/// sensitivity jump conditions at every event (the plastic-impact reset, the root times' own
/// parameter dependence), which the adapter does not provide; differences are accurate enough at
/// n + 1 model runs per gradient (n ≤ 10, 1-2 ms a run).
#include <string>
#include <vector>

namespace underride::optim {

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  [[nodiscard]] virtual int num_variables() const = 0;
  [[nodiscard]] virtual int num_constraints() const = 0;
  virtual void Bounds(double* lower, double* upper) const = 0;
  virtual void StartPoint(double* u) const = 0;
  /// f(u) and g(u); false when the model cannot be evaluated there (the solver backs off).
  virtual bool Evaluate(const double* u, double* f, double* g) = 0;
  /// ∇f (n) and the row-major Jacobian of g (m × n).
  virtual bool Gradient(const double* u, double* grad_f, double* jac_g) = 0;
  [[nodiscard]] virtual std::string VariableName(int i) const { return "u" + std::to_string(i); }
  /// Model evaluations so far (for budgets and reports; 0 if the problem does not count).
  [[nodiscard]] virtual long evaluations() const { return 0; }
  [[nodiscard]] virtual std::string ConstraintName(int j) const { return "g" + std::to_string(j); }
};

struct FiniteDifferenceSettings {
  double step{1e-4};    ///< h, in the scaled variable (fraction of the variable's range)
  bool central{true};   ///< central differences (2n runs); false: forward (n runs)
};

/// An NlpProblem whose Gradient() differences Evaluate(). Caches the last value and gradient
/// point, so a backend that asks for f, g and their derivatives separately runs the model once.
/// Variables from num_model_variables() on are auxiliary (epigraph bounds): f and g are linear
/// in them and independent of the model, so their columns come from AuxiliaryDerivatives()
/// instead of two model runs each.
class FiniteDifferenceNlp : public NlpProblem {
 public:
  explicit FiniteDifferenceNlp(FiniteDifferenceSettings fd = {}) : fd_(fd) {}
  bool Evaluate(const double* u, double* f, double* g) final;
  bool Gradient(const double* u, double* grad_f, double* jac_g) final;
  /// Model evaluations so far (cache hits not counted).
  [[nodiscard]] long evaluations() const override { return evaluations_; }

 protected:
  /// The uncached function: f and g at u.
  virtual bool DoEvaluate(const double* u, double* f, double* g) = 0;
  /// The first variables, which the model sees (default: all).
  [[nodiscard]] virtual int num_model_variables() const { return num_variables(); }
  /// ∂f/∂u_i and the Jacobian column ∂g/∂u_i for the auxiliary variables
  /// i ≥ num_model_variables() (grad_f has n entries, jac_g is m × n row-major; only those
  /// columns are to be written).
  virtual void AuxiliaryDerivatives(const double* u, double* grad_f, double* jac_g) const {
    (void)u, (void)grad_f, (void)jac_g;
  }

 private:
  bool Cached(const double* u, double* f, double* g);
  FiniteDifferenceSettings fd_;
  long evaluations_{0};
  std::vector<double> last_u_, last_g_, grad_u_, grad_f_, jac_g_;
  double last_f_{0.0};
  bool last_ok_{false};
  std::vector<double> lower_, upper_, work_u_, work_g_, work_g2_;
};

/// Phase I of an NLP (the feasibility problem): in the variables (u, τ),
///   minimise τ  subject to  g_j(u) ≤ τ,  lower ≤ u ≤ upper,  τ_lo ≤ τ ≤ τ_hi,
/// whose optimum is the point of least worst violation; any point with τ ≤ 0 is feasible for the
/// original problem. Started at (u₀, max_j g_j(u₀)), which is feasible for it, so a local solver
/// stays in a well-posed problem while it walks into the original feasible set — where an
/// infeasible start leaves SQP's subproblems inconsistent (NLopt SLSQP then converges to an
/// infeasible stationary point) and sends Ipopt into restoration. Delegates to the original
/// problem's (cached, finite-difference) evaluations; τ's derivatives are exact.
class FeasibilityNlp final : public NlpProblem {
 public:
  explicit FeasibilityNlp(NlpProblem& inner);
  [[nodiscard]] int num_variables() const override { return n_ + 1; }
  [[nodiscard]] int num_constraints() const override { return m_; }
  void Bounds(double* lower, double* upper) const override;
  void StartPoint(double* u) const override;
  bool Evaluate(const double* u, double* f, double* g) override;
  bool Gradient(const double* u, double* grad_f, double* jac_g) override;
  [[nodiscard]] std::string VariableName(int i) const override;
  [[nodiscard]] std::string ConstraintName(int j) const override { return inner_.ConstraintName(j); }
  [[nodiscard]] long evaluations() const override { return inner_.evaluations(); }
  /// The start's worst violation max_j g_j(u₀) (the start value of τ).
  [[nodiscard]] double start_violation() const { return tau0_; }

 private:
  NlpProblem& inner_;
  int n_, m_;
  std::vector<double> u0_, g_, grad_, jac_;
  double tau0_{0.0};
};

}  // namespace underride::optim
