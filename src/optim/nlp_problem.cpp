#include "underride/optim/nlp_problem.hpp"

#include <algorithm>
#include <cmath>

namespace underride::optim {

bool FiniteDifferenceNlp::Cached(const double* u, double* f, double* g) {
  const auto n = static_cast<std::size_t>(num_variables());
  const auto m = static_cast<std::size_t>(num_constraints());
  if (last_u_.size() == n && std::equal(u, u + n, last_u_.begin())) {
    *f = last_f_;
    std::copy(last_g_.begin(), last_g_.end(), g);
    return last_ok_;
  }
  last_u_.assign(u, u + n);
  last_g_.assign(m, 0.0);
  ++evaluations_;
  last_ok_ = DoEvaluate(u, &last_f_, last_g_.data());
  if (last_ok_) {
    last_ok_ = std::isfinite(last_f_) &&
               std::all_of(last_g_.begin(), last_g_.end(), [](double v) { return std::isfinite(v); });
  }
  *f = last_f_;
  std::copy(last_g_.begin(), last_g_.end(), g);
  return last_ok_;
}

bool FiniteDifferenceNlp::Evaluate(const double* u, double* f, double* g) { return Cached(u, f, g); }

bool FiniteDifferenceNlp::Gradient(const double* u, double* grad_f, double* jac_g) {
  const int n = num_variables();
  const int m = num_constraints();
  const auto nn = static_cast<std::size_t>(n);
  const auto mm = static_cast<std::size_t>(m);
  if (grad_u_.size() == nn && std::equal(u, u + n, grad_u_.begin())) {
    std::copy(grad_f_.begin(), grad_f_.end(), grad_f);
    std::copy(jac_g_.begin(), jac_g_.end(), jac_g);
    return true;
  }
  if (lower_.size() != nn) {
    lower_.resize(nn);
    upper_.resize(nn);
    Bounds(lower_.data(), upper_.data());
  }
  work_u_.assign(u, u + n);
  work_g_.assign(mm, 0.0);
  work_g2_.assign(mm, 0.0);
  std::vector<double> g0(mm, 0.0);
  double f0 = 0.0;
  if (!Cached(u, &f0, g0.data())) return false;
  const int n_model = num_model_variables();
  for (int i = 0; i < n_model; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    // The step is a fraction of the variable's range (scaled variables), kept inside the box.
    const double range = upper_[ii] - lower_[ii];
    const double h = fd_.step * (range > 0.0 && std::isfinite(range) ? range : 1.0);
    const bool up_ok = u[i] + h <= upper_[ii];
    const bool down_ok = u[i] - h >= lower_[ii];
    double fp = f0, fm = f0;
    double hp = 0.0, hm = 0.0;
    bool ok = true;
    if (fd_.central && up_ok && down_ok) {
      work_u_[ii] = u[i] + h;
      ++evaluations_;
      ok = DoEvaluate(work_u_.data(), &fp, work_g_.data());
      work_u_[ii] = u[i] - h;
      ++evaluations_;
      ok = ok && DoEvaluate(work_u_.data(), &fm, work_g2_.data());
      hp = h;
      hm = h;
    } else if (up_ok) {
      work_u_[ii] = u[i] + h;
      ++evaluations_;
      ok = DoEvaluate(work_u_.data(), &fp, work_g_.data());
      work_g2_ = g0;
      hp = h;
    } else {
      work_u_[ii] = u[i] - h;
      ++evaluations_;
      ok = DoEvaluate(work_u_.data(), &fm, work_g2_.data());
      work_g_ = g0;
      hm = h;
    }
    work_u_[ii] = u[i];
    if (!ok || !std::isfinite(fp) || !std::isfinite(fm)) return false;
    const double den = hp + hm;
    grad_f[i] = (fp - fm) / den;
    for (std::size_t j = 0; j < mm; ++j) jac_g[j * nn + ii] = (work_g_[j] - work_g2_[j]) / den;
  }
  if (n_model < n) AuxiliaryDerivatives(u, grad_f, jac_g);
  grad_u_.assign(u, u + n);
  grad_f_.assign(grad_f, grad_f + n);
  jac_g_.assign(jac_g, jac_g + n * m);
  return true;
}

FeasibilityNlp::FeasibilityNlp(NlpProblem& inner)
    : inner_(inner), n_(inner.num_variables()), m_(inner.num_constraints()),
      u0_(static_cast<std::size_t>(n_)), g_(static_cast<std::size_t>(m_)), grad_(static_cast<std::size_t>(n_)),
      jac_(static_cast<std::size_t>(n_) * static_cast<std::size_t>(m_)) {
  inner_.StartPoint(u0_.data());
  std::vector<double> lo(u0_.size()), hi(u0_.size());
  inner_.Bounds(lo.data(), hi.data());
  for (std::size_t i = 0; i < u0_.size(); ++i) u0_[i] = std::clamp(u0_[i], lo[i], hi[i]);
  double f = 0.0;
  tau0_ = inner_.Evaluate(u0_.data(), &f, g_.data()) && m_ > 0 ? *std::max_element(g_.begin(), g_.end()) : 0.0;
}

void FeasibilityNlp::Bounds(double* lower, double* upper) const {
  inner_.Bounds(lower, upper);
  // τ ≥ −1: every constraint is normalised (μ/q − 1 ≥ −1); the upper end only has to hold τ₀.
  lower[n_] = -1.0;
  upper[n_] = std::max(tau0_, 0.0) + 1.0;
}

void FeasibilityNlp::StartPoint(double* u) const {
  std::copy(u0_.begin(), u0_.end(), u);
  u[n_] = std::clamp(tau0_, -1.0, std::max(tau0_, 0.0) + 1.0);
}

bool FeasibilityNlp::Evaluate(const double* u, double* f, double* g) {
  double fi = 0.0;
  if (!inner_.Evaluate(u, &fi, g_.data())) return false;
  for (std::size_t j = 0; j < g_.size(); ++j) g[j] = g_[j] - u[n_];
  *f = u[n_];
  return true;
}

bool FeasibilityNlp::Gradient(const double* u, double* grad_f, double* jac_g) {
  if (!inner_.Gradient(u, grad_.data(), jac_.data())) return false;
  const auto n = static_cast<std::size_t>(n_);
  std::fill(grad_f, grad_f + n, 0.0);
  grad_f[n] = 1.0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(m_); ++j) {
    std::copy(jac_.begin() + static_cast<std::ptrdiff_t>(j * n), jac_.begin() + static_cast<std::ptrdiff_t>((j + 1) * n),
              jac_g + j * (n + 1));
    jac_g[j * (n + 1) + n] = -1.0;
  }
  return true;
}

std::string FeasibilityNlp::VariableName(int i) const {
  return i < n_ ? inner_.VariableName(i) : std::string("phase1_tau");
}

}  // namespace underride::optim

