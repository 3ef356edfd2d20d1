#include "underride/optim/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "underride/common/error.hpp"

namespace underride::optim {
namespace {

constexpr double kIpoptBoundPush = 0.2;

using Ipopt::Index;
using Ipopt::Number;

/// Ipopt's view of an NlpProblem: dense Jacobian, no Hessian (L-BFGS). Remembers the best
/// feasible iterate it saw, since an interior-point run on a non-smooth problem may end worse.
class Adapter final : public Ipopt::TNLP {
 public:
  Adapter(NlpProblem& p, const std::vector<double>& u0, const SolverOptions& o)
      : p_(p), u0_(u0), o_(o), n_(p.num_variables()), m_(p.num_constraints()),
        g_(static_cast<std::size_t>(m_)), grad_(static_cast<std::size_t>(n_)),
        jac_(static_cast<std::size_t>(n_ * m_)), evals0_(p.evaluations()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = n_ * m_;
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    p_.Bounds(xl, xu);
    for (Index j = 0; j < m_; ++j) {
      gl[j] = -1e19;
      gu[j] = 0.0;
    }
    return true;
  }
  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) std::copy(u0_.begin(), u0_.end(), x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    return Eval(x) && (f = f_, true);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* gf) override {
    if (!p_.Gradient(x, grad_.data(), jac_.data())) return false;
    std::copy(grad_.begin(), grad_.end(), gf);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!Eval(x)) return false;
    std::copy(g_.begin(), g_.end(), g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col,
                  Number* values) override {
    if (values == nullptr) {
      for (Index j = 0; j < m_; ++j)
        for (Index i = 0; i < n_; ++i) {
          row[j * n_ + i] = j;
          col[j * n_ + i] = i;
        }
      return true;
    }
    if (!p_.Gradient(x, grad_.data(), jac_.data())) return false;
    std::copy(jac_.begin(), jac_.end(), values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    final_u_.assign(x, x + n);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj, Number inf_pr, Number,
                             Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (o_.progress) o_.progress(iter, obj, inf_pr);
    if (reached_stop_) return false;
    // Stall test: on the kinked minimax valley of μ_a the KKT error does not vanish, so Ipopt
    // would spend its whole budget creeping; stop once the best feasible objective has not
    // improved by more than 1e-5 (relative) for options.stall_iterations iterations.
    if (o_.stall_iterations > 0 && !best_u_.empty()) {
      // (The first feasible point starts the count: ∞ − 1e-5·∞ would be NaN and never reset it.)
      if (!std::isfinite(stall_f_) || best_f_ < stall_f_ - 1e-5 * std::abs(stall_f_)) {
        stall_f_ = best_f_;
        stall_iter_ = iter;
      } else if (iter - stall_iter_ >= o_.stall_iterations) {
        stalled_ = true;
        return false;
      }
    }
    return p_.evaluations() - evals0_ < o_.max_evaluations;
  }

  /// Evaluates and keeps the best feasible point seen.
  bool Eval(const Number* x) {
    if (!p_.Evaluate(x, &f_, g_.data())) return false;
    if (MaxViolation(g_) <= o_.constraint_tolerance && (best_u_.empty() || f_ < best_f_)) {
      best_u_.assign(x, x + n_);
      best_f_ = f_;
      reached_stop_ = reached_stop_ || best_f_ <= o_.stop_objective;
    }
    return true;
  }

  NlpProblem& p_;
  const std::vector<double>& u0_;
  const SolverOptions& o_;
  Index n_, m_;
  std::vector<double> g_, grad_, jac_;
  double f_{0.0};
  long evals0_;
  Ipopt::SolverReturn status_{Ipopt::UNASSIGNED};
  std::vector<double> final_u_, best_u_;
  double best_f_{0.0};
  double stall_f_{std::numeric_limits<double>::infinity()};
  int stall_iter_{0};
  bool stalled_{false};
  bool reached_stop_{false};
  int iterations_{0};
};

const char* ReturnName(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS: return "SUCCESS";
    case Ipopt::MAXITER_EXCEEDED: return "MAXITER_EXCEEDED";
    case Ipopt::CPUTIME_EXCEEDED: return "CPUTIME_EXCEEDED";
    case Ipopt::STOP_AT_TINY_STEP: return "STOP_AT_TINY_STEP";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "STOP_AT_ACCEPTABLE_POINT";
    case Ipopt::LOCAL_INFEASIBILITY: return "LOCAL_INFEASIBILITY";
    case Ipopt::USER_REQUESTED_STOP: return "USER_REQUESTED_STOP";
    case Ipopt::FEASIBLE_POINT_FOUND: return "FEASIBLE_POINT_FOUND";
    case Ipopt::DIVERGING_ITERATES: return "DIVERGING_ITERATES";
    case Ipopt::RESTORATION_FAILURE: return "RESTORATION_FAILURE";
    case Ipopt::ERROR_IN_STEP_COMPUTATION: return "ERROR_IN_STEP_COMPUTATION";
    case Ipopt::INVALID_NUMBER_DETECTED: return "INVALID_NUMBER_DETECTED";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM: return "TOO_FEW_DEGREES_OF_FREEDOM";
    case Ipopt::INVALID_OPTION: return "INVALID_OPTION";
    case Ipopt::OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case Ipopt::INTERNAL_ERROR: return "INTERNAL_ERROR";
    case Ipopt::UNASSIGNED: return "UNASSIGNED";
  }
  return "UNKNOWN";
}

}  // namespace

SolverResult IpoptSolver::DoSolve(NlpProblem& problem, const std::vector<double>& u0,
                                  const SolverOptions& options) const {
  Ipopt::SmartPtr<Adapter> nlp = new Adapter(problem, u0, options);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  app->Options()->SetNumericValue("acceptable_tol", 1e3 * options.tolerance);
  app->Options()->SetIntegerValue("acceptable_iter", 5);
  // μ_a is a maximum over time: at a minimax optimum the dual infeasibility of the smooth model
  // does not vanish, so an objective that stops changing counts as acceptable.
  app->Options()->SetNumericValue("acceptable_obj_change_tol", 1e-6);
  // The variables are scaled to the unit box already; Ipopt's gradient-based scaling would undo
  // the normalisation of the constraints.
  app->Options()->SetStringValue("nlp_scaling_method", "none");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // Bounds are hard: the model is never evaluated outside the declared box.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("honor_original_bounds", "yes");
  // The start is moved 20 % of each range inside its bounds (κ₁ = κ₂ of Ipopt's initial-point
  // projection; Ipopt's default 1 %). A start on the box's faces can sit where the model is
  // degenerate in a variable — the thesis's 'arbitrary' guard has n_c = 1 and v_c = 0, and with
  // a linear damper the knee has no effect, so v_c has no gradient there — and the iterates then
  // stay in that family (for constraint set 3 its best design is 0.7 % infeasible; from 1 %
  // inside, Ipopt ends there, from 20 % inside it reaches the blow-off designs that are feasible).
  app->Options()->SetNumericValue("bound_push", kIpoptBoundPush);
  app->Options()->SetNumericValue("bound_frac", kIpoptBoundPush);
  const Ipopt::ApplicationReturnStatus init = app->Initialize();
  if (init != Ipopt::Solve_Succeeded) throw SolverError("Ipopt: initialisation failed");
  app->OptimizeTNLP(nlp);

  SolverResult r;
  r.backend_status = ReturnName(nlp->status_);
  r.iterations = nlp->iterations_;
  r.u = nlp->final_u_.empty() ? u0 : nlp->final_u_;
  switch (nlp->status_) {
    case Ipopt::SUCCESS: r.status = SolverStatus::kSolved; break;
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
    case Ipopt::STOP_AT_TINY_STEP:
    case Ipopt::FEASIBLE_POINT_FOUND: r.status = SolverStatus::kAcceptable; break;
    case Ipopt::USER_REQUESTED_STOP:
      r.status = nlp->reached_stop_ ? SolverStatus::kSolved
                 : nlp->stalled_    ? SolverStatus::kAcceptable
                                    : SolverStatus::kMaxIterations;
      if (nlp->reached_stop_)
        r.backend_status = "STOP_OBJECTIVE_REACHED";
      else if (nlp->stalled_)
        r.backend_status = "STALLED (best feasible objective unchanged for " +
                           std::to_string(options.stall_iterations) + " iterations)";
      break;
    case Ipopt::MAXITER_EXCEEDED:
    case Ipopt::CPUTIME_EXCEEDED: r.status = SolverStatus::kMaxIterations; break;
    case Ipopt::LOCAL_INFEASIBILITY: r.status = SolverStatus::kInfeasible; break;
    default: r.status = SolverStatus::kFailed; break;
  }
  // A non-smooth landscape can leave the interior point worse than an iterate it passed: return
  // the best feasible point seen when it beats the final one.
  if (!nlp->best_u_.empty()) {
    double f = 0.0;
    std::vector<double> g(static_cast<std::size_t>(problem.num_constraints()));
    const bool ok = problem.Evaluate(r.u.data(), &f, g.data());
    if (!ok || MaxViolation(g) > options.constraint_tolerance || nlp->best_f_ < f) {
      r.u = nlp->best_u_;
      if (r.status == SolverStatus::kFailed || r.status == SolverStatus::kInfeasible)
        r.status = SolverStatus::kAcceptable;
    }
  }
  return r;
}

}  // namespace underride::optim
