#include "underride/fe/material_models.hpp"

#include <algorithm>

namespace underride::fe {

MatParams MakeMatParams(const Model& m, const Material& mat, Curve* table) {
  MatParams p;
  p.type = mat.type;
  p.rho = mat.density;
  p.E = mat.youngs;
  p.nu = mat.poisson;
  if (p.E > 0.0) {
    p.G = p.E / (2.0 * (1.0 + p.nu));
    p.K = p.E / (3.0 * (1.0 - 2.0 * p.nu));
    p.lambda = p.E * p.nu / ((1.0 + p.nu) * (1.0 - 2.0 * p.nu));
  }
  p.sigy = mat.yield;
  p.Ep = PlasticModulus(mat.youngs, mat.tangent);
  p.beta = mat.type == MaterialType::kPlasticKinematic ? mat.beta : 1.0;
  p.cs_c = mat.cs_c;
  p.cs_p = mat.cs_p > 0.0 ? mat.cs_p : 1.0;
  p.vp = mat.vp;
  p.fail = mat.fail_strain;
  auto curve = [&](Index i) -> const Curve* {
    return i == kNone ? nullptr : &m.curves[static_cast<std::size_t>(i)];
  };
  p.lc_yield_rate = curve(mat.yield_vs_rate);
  p.lc_E_rate = curve(mat.youngs_vs_rate);
  p.lc_Et_rate = curve(mat.tangent_vs_rate);
  p.lc_rate_scale = curve(mat.rate_scale);
  if (mat.type == MaterialType::kPiecewiseLinear) {
    if (mat.stress_vs_plastic != kNone) {
      p.lc_stress = curve(mat.stress_vs_plastic);
    } else if (!mat.eps_table.empty() && table != nullptr) {
      table->id = mat.id;
      table->x = mat.eps_table;
      table->y = mat.es_table;
      table->extrapolate = Curve::Extrapolation::kLinear;
      p.lc_stress = table;
    }
  }
  // yield floor: σ_y never falls below it (hardening moduli ≥ 0, rate factors ≥ 1)
  if (p.type == MaterialType::kPlasticKinematic) {
    p.yield_floor = p.sigy;
  } else if (p.type == MaterialType::kPiecewiseLinear && !p.lc_stress && !p.lc_rate_scale) {
    p.yield_floor = p.sigy;
  } else if (p.type == MaterialType::kStrainRatePlasticity && p.lc_yield_rate && !p.lc_E_rate && !p.lc_Et_rate) {
    const Curve& c = *p.lc_yield_rate;
    double lo = c.y.front();
    for (double y : c.y) lo = std::min(lo, y);
    // linear extrapolation toward rate 0 can dip below the first point
    if (c.extrapolate == Curve::Extrapolation::kLinear && c.x.size() > 1) {
      const double s0 = (c.y[1] - c.y[0]) / (c.x[1] - c.x[0]);
      if (s0 > 0.0) lo = std::min(lo, c.y[0] - s0 * std::max(c.x[0], 0.0));
    }
    p.yield_floor = std::max(0.0, 0.999 * lo);
  }
  p.yield_floor_sq = p.yield_floor * p.yield_floor * (1.0 - 1e-12);
  return p;
}

}  // namespace underride::fe
