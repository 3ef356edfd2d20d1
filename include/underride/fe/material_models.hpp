#pragma once
/// @file material_models.hpp
/// Material-point stress updates for the explicit engine (hypoelastic, small increments, in the
/// element's co-rotational or Jaumann-rotated frame). Components: σ = (xx, yy, zz, xy, yz, zx),
/// strain increments Δε with TENSOR shears (Δε_xy = ½Δγ_xy).
///
/// Elastic:  Δσ = λ tr(Δε) I + 2G Δε.
/// J2 plasticity (003, 019, 024), radial return: s* = s_n + 2G Δe (minus back stress α for 003),
///   q* = √(3/2 s*:s*); if q* > σ_y solve  g(Δp) = q* − (3G + (1−β)E_p) Δp − σ_y(ε̄ᵖ+Δp, ε̄̇) = 0
///   (safeguarded Newton), s = α + (1 − 3G Δp / q*) s*.
/// Yield stress σ_y(ε̄ᵖ, ε̄̇):
///   003  (1 + (ε̄̇/C)^{1/P}) (σ₀ + β E_p ε̄ᵖ), E_p = E E_T/(E − E_T), back stress
///        α̇ = (1−β)(2/3) E_p ε̄̇ᵖ n (mixed kinematic/isotropic hardening);
///   019  σ₀(ε̄̇) + E_p(ε̄̇) ε̄ᵖ with LC1 (and E, E_T from LC2/LC3 when given) — MODEL.md §9;
///   024  f(ε̄ᵖ) from LCSS / (EPS, ES) table / SIGY + E_p ε̄ᵖ, times (1 + (ε̄̇/C)^{1/P}) or LCSR(ε̄̇).
/// Strain rate: VP = 0 the total effective strain rate ε̄̇ = √(2/3 ε̇:ε̇) of the step (MODEL.md §9);
/// VP = 1 the effective plastic strain rate Δp/Δt (viscoplastic; solved implicitly).
#include <algorithm>
#include <cmath>

#include "underride/fe/model.hpp"

namespace underride::fe {

/// A material's parameters resolved for the hot loop (curve pointers, derived moduli).
struct MatParams {
  MaterialType type{MaterialType::kElastic};
  double rho{0}, E{0}, nu{0}, G{0}, K{0}, lambda{0};
  double sigy{0}, Ep{0}, beta{1.0}, cs_c{0}, cs_p{1}, vp{0}, fail{0};
  const Curve* lc_yield_rate{nullptr};  ///< 019 LC1
  const Curve* lc_E_rate{nullptr};      ///< 019 LC2
  const Curve* lc_Et_rate{nullptr};     ///< 019 LC3
  const Curve* lc_stress{nullptr};      ///< 024 LCSS or the EPS/ES table
  const Curve* lc_rate_scale{nullptr};  ///< 024 LCSR
  /// A lower bound of σ_y over all ε̄ᵖ ≥ 0 and rates (0 = unknown): points below it skip the
  /// yield-stress evaluation.
  double yield_floor{0.0};
  [[nodiscard]] bool plastic() const {
    return type == MaterialType::kPlasticKinematic || type == MaterialType::kStrainRatePlasticity ||
           type == MaterialType::kPiecewiseLinear;
  }
  [[nodiscard]] bool kinematic() const { return type == MaterialType::kPlasticKinematic && beta < 1.0; }
  /// Dilatational modulus λ + 2G (wave speeds, hourglass).
  [[nodiscard]] double M() const { return lambda + 2.0 * G; }
};

/// Builds MatParams; `table` receives the EPS/ES curve of 024 (must outlive the params).
MatParams MakeMatParams(const Model& m, const Material& mat, Curve* table);

/// Per integration point history.
struct PointState {
  double s[6]{0, 0, 0, 0, 0, 0};  ///< Cauchy stress (co-rotational frame)
  double eps_p{0.0};              ///< effective plastic strain ε̄ᵖ
  double rate{0.0};               ///< effective strain rate used in the last update
};

inline double CowperSymonds(double rate, double c, double p) {
  if (c <= 0.0 || rate <= 0.0) return 1.0;
  return 1.0 + std::pow(rate / c, 1.0 / p);
}

/// E_p = E E_T / (E − E_T).
inline double PlasticModulus(double E, double Et) { return (Et > 0.0 && Et < E) ? E * Et / (E - Et) : 0.0; }

/// Current Young's modulus (019 LC2 may make it rate dependent).
inline double YoungsAt(const MatParams& p, double rate) {
  if (p.lc_E_rate) return EvalCurve(*p.lc_E_rate, rate);
  return p.E;
}

/// Yield stress σ_y(ε̄ᵖ, ε̄̇) (isotropic part) for the plastic materials.
inline double YieldStress(const MatParams& p, double ep, double rate) {
  switch (p.type) {
    case MaterialType::kPlasticKinematic:
      return CowperSymonds(rate, p.cs_c, p.cs_p) * (p.sigy + p.beta * p.Ep * ep);
    case MaterialType::kStrainRatePlasticity: {
      const double s0 = EvalCurve(*p.lc_yield_rate, rate);
      double Ep = p.Ep;
      if (p.lc_Et_rate || p.lc_E_rate) {
        const double E = YoungsAt(p, rate);
        const double Et = p.lc_Et_rate ? EvalCurve(*p.lc_Et_rate, rate) : p.Ep * E / (p.Ep + E);
        Ep = PlasticModulus(E, Et);
      }
      return s0 + Ep * ep;
    }
    case MaterialType::kPiecewiseLinear: {
      const double f = p.lc_stress ? EvalCurve(*p.lc_stress, ep) : p.sigy + p.Ep * ep;
      const double scale = p.lc_rate_scale ? EvalCurve(*p.lc_rate_scale, rate)
                                           : CowperSymonds(rate, p.cs_c, p.cs_p);
      return f * scale;
    }
    default:
      return 1e300;
  }
}

/// Updates one point: st.s (in/out), st.eps_p, st.rate, `back` (003 kinematic, may be null).
/// `de` strain increment (tensor shears), dt > 0. Returns nothing; pure in its arguments.
inline void UpdateStress3D(const MatParams& p, PointState& st, double* back, const double de[6],
                           double dt) {
  const double tr = de[0] + de[1] + de[2];
  double rate_total = 0.0;
  if (p.plastic() || p.lc_E_rate) {
    const double dd = de[0] * de[0] + de[1] * de[1] + de[2] * de[2] +
                      2.0 * (de[3] * de[3] + de[4] * de[4] + de[5] * de[5]);
    rate_total = std::sqrt(2.0 / 3.0 * dd) / dt;
  }
  double G = p.G, lambda = p.lambda;
  if (p.lc_E_rate) {
    const double E = YoungsAt(p, rate_total);
    G = E / (2.0 * (1.0 + p.nu));
    lambda = E * p.nu / ((1.0 + p.nu) * (1.0 - 2.0 * p.nu));
  }
  // elastic trial
  const double lt = lambda * tr;
  st.s[0] += lt + 2.0 * G * de[0];
  st.s[1] += lt + 2.0 * G * de[1];
  st.s[2] += lt + 2.0 * G * de[2];
  st.s[3] += 2.0 * G * de[3];
  st.s[4] += 2.0 * G * de[4];
  st.s[5] += 2.0 * G * de[5];
  if (!p.plastic()) return;

  const double mean = (st.s[0] + st.s[1] + st.s[2]) / 3.0;
  double xi[6] = {st.s[0] - mean, st.s[1] - mean, st.s[2] - mean, st.s[3], st.s[4], st.s[5]};
  if (back)
    for (int i = 0; i < 6; ++i) xi[i] -= back[i];
  const double j2x2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2] +
                      2.0 * (xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5]);
  const double q = std::sqrt(1.5 * j2x2);
  if (q < p.yield_floor) {  // certainly elastic
    st.rate = rate_total;
    return;
  }
  const bool visco = p.vp > 0.5;
  const double rate0 = visco ? 0.0 : rate_total;
  const double sy0 = YieldStress(p, st.eps_p, rate0);
  if (q <= sy0) {
    st.rate = rate_total;
    return;
  }
  const double kin = (p.kinematic() ? (1.0 - p.beta) * p.Ep : 0.0);
  const double g3 = 3.0 * G + kin;
  // Fast path: at a fixed rate (VP = 0) the yield stress of 003, 019 (without LC2/LC3) and 024
  // (SIGY/ETAN) is linear in ε̄ᵖ, so g(Δp) = 0 has the closed form Δp = (q − σ_y)/(g3 + H).
  if (!visco && !p.lc_E_rate && !p.lc_Et_rate && !p.lc_stress && p.lc_rate_scale == nullptr) {
    double H = 0.0;
    if (p.type == MaterialType::kPlasticKinematic) H = CowperSymonds(rate0, p.cs_c, p.cs_p) * p.beta * p.Ep;
    else if (p.type == MaterialType::kStrainRatePlasticity) H = p.Ep;
    else H = CowperSymonds(rate0, p.cs_c, p.cs_p) * p.Ep;
    const double dp = (q - sy0) / (g3 + H);
    const double factor = 3.0 * G * dp / q;
    for (int i = 0; i < 6; ++i) st.s[i] -= factor * xi[i];
    if (back) {
      const double c = kin * dp / q;
      for (int i = 0; i < 6; ++i) back[i] += c * xi[i];
    }
    st.eps_p += dp;
    st.rate = rate_total;
    return;
  }
  auto g = [&](double dp) {
    const double r = visco ? dp / dt : rate_total;
    return q - g3 * dp - YieldStress(p, st.eps_p + dp, r);
  };
  // safeguarded Newton on [0, q/g3]: g(0) > 0, g(q/g3) < 0 since σ_y > 0
  double lo = 0.0, hi = q / g3;
  double dp = (q - sy0) / (g3 + std::max(0.0, p.Ep));
  if (!(dp > lo && dp < hi)) dp = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double gv = g(dp);
    if (gv > 0.0) lo = dp; else hi = dp;
    const double h = 1e-7 * std::max(dp, 1e-12);
    const double dg = (g(dp + h) - gv) / h;
    double next = (dg < 0.0) ? dp - gv / dg : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - dp) <= 1e-12 * std::max(dp, 1e-30) || hi - lo <= 1e-14 * hi) {
      dp = next;
      break;
    }
    dp = next;
  }
  const double factor = 3.0 * G * dp / q;  // s = α + (1 − factor) ξ*
  for (int i = 0; i < 6; ++i) st.s[i] -= factor * xi[i];
  if (back) {
    const double c = kin * dp / q;  // α += (2/3)(1−β)E_p Δp · (3/2) ξ/q
    for (int i = 0; i < 6; ++i) back[i] += c * xi[i];
  }
  st.eps_p += dp;
  st.rate = visco ? dp / dt : rate_total;
}

/// Plane-stress update (shells): de[2] (Δε_zz) is unknown and returned so that σ_zz = 0.
/// Elastic guess Δε_zz = −λ/(λ+2G)(Δε_xx+Δε_yy) (exact when elastic), then secant iterations.
inline void UpdateStressPlane(const MatParams& p, PointState& st, double* back, double de[6], double dt) {
  const PointState s0 = st;
  double b0[6] = {0, 0, 0, 0, 0, 0};
  if (back)
    for (int i = 0; i < 6; ++i) b0[i] = back[i];
  const double lam = p.lambda, M = p.M();
  double x0 = -(lam * (de[0] + de[1]) + s0.s[2]) / M;
  de[2] = x0;
  UpdateStress3D(p, st, back, de, dt);
  if (!p.plastic() && !p.lc_E_rate) {
    st.s[2] = 0.0;
    return;
  }
  double r0 = st.s[2];
  const double tol = 1e-9 * (std::abs(st.s[0]) + std::abs(st.s[1]) + std::abs(st.s[3]) + 1e-30);
  if (std::abs(r0) <= tol) {
    st.s[2] = 0.0;
    return;
  }
  double x1 = x0 - r0 / M;
  for (int it = 0; it < 20; ++it) {
    st = s0;
    if (back)
      for (int i = 0; i < 6; ++i) back[i] = b0[i];
    de[2] = x1;
    UpdateStress3D(p, st, back, de, dt);
    const double r1 = st.s[2];
    if (std::abs(r1) <= tol) break;
    const double slope = (r1 - r0) / (x1 - x0);
    const double x2 = (slope != 0.0 && std::isfinite(slope)) ? x1 - r1 / slope : x1 - r1 / M;
    x0 = x1;
    r0 = r1;
    x1 = x2;
  }
  st.s[2] = 0.0;
}

/// Beam fibre update (uniaxial stress σ = s[0] with transverse shears τ_xy = s[3], τ_xz = s[5]):
/// trial σ* = σ + E Δε, τ* = τ + κG Δγ (engineering shear increments, κ the shear factor);
/// J2 in this subspace, σ̄ = √(σ² + 3τ²); return along the normal: σ = σ*/(1 + E Δp/σ̄),
/// τ = τ*/(1 + 3κG Δp/σ̄), with Δp solving σ̄(Δp)² = σ_y(ε̄ᵖ+Δp)² (safeguarded Newton).
/// Effective strain rate √(ε̇² + γ̇²/3). With 003's kinematic hardening (β < 1, `back` = the
/// fibre's back stress, 6 slots of which 0, 3, 5 are used) the same return acts on s − α.
inline void UpdateStressBeam(const MatParams& p, PointState& st, double* back, double de, double dgxy,
                             double dgxz, double kappa, double dt) {
  const double E = p.E, G = kappa * p.G;
  st.s[0] += E * de;
  st.s[3] += G * dgxy;
  st.s[5] += G * dgxz;
  if (!p.plastic()) return;
  const double rate = dt > 0.0 ? std::sqrt(de * de + (dgxy * dgxy + dgxz * dgxz) / 3.0) / dt : 0.0;
  // relative stress ξ = s − α (α: the back stress of 003 with β < 1, on σ, τ_xy, τ_xz)
  const double a0 = back ? back[0] : 0.0, a3 = back ? back[3] : 0.0, a5 = back ? back[5] : 0.0;
  const double sx = st.s[0] - a0, t3 = st.s[3] - a3, t5 = st.s[5] - a5, t2 = t3 * t3 + t5 * t5;
  const double q = std::sqrt(sx * sx + 3.0 * t2);
  const bool visco = p.vp > 0.5;
  const double sy0 = YieldStress(p, st.eps_p, visco ? 0.0 : rate);
  if (q <= sy0) {
    st.rate = rate;
    return;
  }
  // Return along the flow direction (ξ_σ, 3ξ_τ)/q: Δε_σᵖ = Δε̄ᵖ ξ_σ/q, Δγᵖ = 3Δε̄ᵖ ξ_τ/q; the back
  // stress moves by H Δε_σᵖ and (H/3) Δγᵖ with H = (1 − β) Eₚ (uniaxially dα = H dεᵖ, as in 3-D
  // dα = ⅔ H dεᵖ), so ξ shrinks by (E + H) and (3G + H): ξ = ξ_trial / (1 + C Δε̄ᵖ/σ_y) with the
  // isotropic yield σ_y (β Eₚ for 003) at the end of the step.
  const double H = p.kinematic() ? (1.0 - p.beta) * p.Ep : 0.0;
  const double ca = E + H, ct = 3.0 * G + H;
  auto f = [&](double dp) {
    const double sy = YieldStress(p, st.eps_p + dp, visco ? dp / dt : rate);
    const double a = sx / (1.0 + ca * dp / sy), b2 = t2 / ((1.0 + ct * dp / sy) * (1.0 + ct * dp / sy));
    return std::sqrt(a * a + 3.0 * b2) - sy;
  };
  double lo = 0.0, hi = q / std::min(ca, ct);
  double dp = (q - sy0) / (std::max(ca, ct) + std::max(0.0, p.Ep));
  for (int it = 0; it < 60; ++it) {
    const double fv = f(dp);
    if (fv > 0.0) lo = dp; else hi = dp;
    const double h = 1e-7 * std::max(dp, 1e-12);
    const double df = (f(dp + h) - fv) / h;
    double next = df < 0.0 ? dp - fv / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - dp) <= 1e-12 * std::max(dp, 1e-30)) {
      dp = next;
      break;
    }
    dp = next;
  }
  const double sy = YieldStress(p, st.eps_p + dp, visco ? dp / dt : rate);
  const double xs = sx / (1.0 + ca * dp / sy), x3 = t3 / (1.0 + ct * dp / sy), x5 = t5 / (1.0 + ct * dp / sy);
  if (back) {
    back[0] += H * dp * xs / sy;
    back[3] += H * dp * x3 / sy;
    back[5] += H * dp * x5 / sy;
  }
  st.s[0] = xs + (back ? back[0] : 0.0);
  st.s[3] = x3 + (back ? back[3] : 0.0);
  st.s[5] = x5 + (back ? back[5] : 0.0);
  st.eps_p += dp;
  st.rate = visco ? dp / dt : rate;
}

}  // namespace underride::fe
