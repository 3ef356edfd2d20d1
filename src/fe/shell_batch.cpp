/// @file shell_batch.cpp
/// The Belytschko–Tsay shell kernel of kernels.cpp for kBatchLanes consecutive quads at once.
///
/// Every quantity of ShellUpdate becomes an array over the lanes and every statement a loop over
/// them, in the same order of operations, so each lane computes the same IEEE operations on the
/// same operands as ShellUpdate does for that element (the file is built with -ffp-contract=off:
/// no fused multiply-adds either way). The compiler turns the lane loops into SIMD instructions;
/// the function is cloned for AVX-512, AVX2 and the baseline ISA and the loader picks the best
/// the CPU has. The results are the scalar kernel's bit for bit, which the unit test
/// "batched shell kernel = one-element kernel bit for bit" checks on distorted, plastic elements.
///
/// A point that yields or may yield takes the plane-stress return from its state at t_n: on the
/// lanes (PlaneReturnBatch: UpdateStressPlane's own iterations, lane by lane) for the
/// closed-form materials, else through the scalar UpdateStressPlane, as ShellUpdate would run
/// it. A batch with a triangle or a degenerate element is handed back (ShellUpdateBatch returns
/// false before it changes anything, and the caller runs ShellUpdate on each element).
#include <algorithm>
#include <cmath>

#include "batch_lanes.hpp"
#include "kernels.hpp"

namespace underride::fe::detail {

bool ShellBatchable(const Block& b, double dt) {
  return b.kind == BlockKind::kShell && dt > 0.0 && !b.rigid && b.back.empty() && b.mat.lc_E_rate == nullptr &&
         b.nip >= 1;
}

namespace {
constexpr int W = kBatchLanes;

/// The co-rotational frame, local coordinates and area of a batch (ShellUpdate's arithmetic).
struct BatchFrame {
  alignas(64) double X[4][3][W];
  alignas(64) double e1[3][W], e2[3][W], e3[3][W], n3[W], xl[4][W], yl[4][W], A[W];
};

/// r₃₁ × r₄₂ and its length n₃ (= 2A).
[[gnu::always_inline]] inline void NormalOf(const double (&X)[4][3][W], double (&e3)[3][W], double (&n3)[W]) {
  alignas(64) double r31[3][W], r42[3][W];
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) {
      r31[i][l] = X[2][i][l] - X[0][i][l];
      r42[i][l] = X[3][i][l] - X[1][i][l];
    }
  for (int l = 0; l < W; ++l) {
    e3[0][l] = r31[1][l] * r42[2][l] - r31[2][l] * r42[1][l];
    e3[1][l] = r31[2][l] * r42[0][l] - r31[0][l] * r42[2][l];
    e3[2][l] = r31[0][l] * r42[1][l] - r31[1][l] * r42[0][l];
    n3[l] = std::sqrt(e3[0][l] * e3[0][l] + e3[1][l] * e3[1][l] + e3[2][l] * e3[2][l]);
  }
}

/// Fills g for the quads of cn[0 .. 4W); false when one of them is degenerate (n₃ or A not > 0).
[[gnu::always_inline]] inline bool MakeBatchFrame(const Engine& eng, const Index* cn, BatchFrame& g) {
  auto& X = g.X;
  auto& e1 = g.e1;
  auto& e2 = g.e2;
  auto& e3 = g.e3;
  const auto& n3 = g.n3;
  lanes::GatherNodal(eng.x, cn, X);
  NormalOf(X, e3, g.n3);
  alignas(64) double r21[3][W], n1[W], pr[W];
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) r21[i][l] = X[1][i][l] - X[0][i][l];
  bool ok = true;
  for (int l = 0; l < W; ++l) ok = ok && n3[l] > 0.0;
  if (!ok) return false;
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) e3[i][l] /= n3[l];
  for (int l = 0; l < W; ++l) pr[l] = r21[0][l] * e3[0][l] + r21[1][l] * e3[1][l] + r21[2][l] * e3[2][l];
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) e1[i][l] = r21[i][l] - pr[l] * e3[i][l];
  for (int l = 0; l < W; ++l) n1[l] = std::sqrt(e1[0][l] * e1[0][l] + e1[1][l] * e1[1][l] + e1[2][l] * e1[2][l]);
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < W; ++l) e1[i][l] /= n1[l];
  for (int l = 0; l < W; ++l) {
    e2[0][l] = e3[1][l] * e1[2][l] - e3[2][l] * e1[1][l];
    e2[1][l] = e3[2][l] * e1[0][l] - e3[0][l] * e1[2][l];
    e2[2][l] = e3[0][l] * e1[1][l] - e3[1][l] * e1[0][l];
  }
  for (int I = 0; I < 4; ++I)
    for (int l = 0; l < W; ++l) {
      const double d0 = X[I][0][l] - X[0][0][l], d1 = X[I][1][l] - X[0][1][l], d2 = X[I][2][l] - X[0][2][l];
      g.xl[I][l] = d0 * e1[0][l] + d1 * e1[1][l] + d2 * e1[2][l];
      g.yl[I][l] = d0 * e2[0][l] + d1 * e2[1][l] + d2 * e2[2][l];
    }
  const auto& xl = g.xl;
  const auto& yl = g.yl;
  for (int l = 0; l < W; ++l)
    g.A[l] = 0.5 * ((xl[2][l] - xl[0][l]) * (yl[3][l] - yl[1][l]) - (xl[3][l] - xl[1][l]) * (yl[2][l] - yl[0][l]));
  for (int l = 0; l < W; ++l) ok = ok && g.A[l] > 0.0;
  return ok;
}

/// The stable step ℓ_s / c of each lane, ℓ_s = A / max side with A = ½n₃ (ShellStepOfGeometry),
/// c² = E/(ρ(1 − ν²)).
[[gnu::always_inline]] inline void BatchStableStep(const Block& b, std::size_t e0, const double (&X)[4][3][W],
                                                   const double (&n3)[W], double* c, double* dt) {
  const MatParams& mp = b.mat;
  for (int l = 0; l < W; ++l) {
    const double msf = b.mass_factor.empty() ? 1.0 : b.mass_factor[e0 + static_cast<std::size_t>(l)];
    c[l] = std::sqrt(mp.E / (mp.rho * msf * (1.0 - mp.nu * mp.nu)));
  }
  alignas(64) double ls[W];
  for (int l = 0; l < W; ++l) ls[l] = 0.0;
  for (int I = 0; I < 4; ++I)
    for (int l = 0; l < W; ++l) {
      const int J = (I + 1) % 4;
      const double d0 = X[J][0][l] - X[I][0][l], d1 = X[J][1][l] - X[I][1][l], d2 = X[J][2][l] - X[I][2][l];
      ls[l] = std::max(ls[l], d0 * d0 + d1 * d1 + d2 * d2);
    }
  for (int l = 0; l < W; ++l) dt[l] = 1.0 * (0.5 * n3[l]) / std::sqrt(ls[l]) / c[l];
}

/// Whether the material's yielding points can take PlaneReturnBatch: UpdateStress3D's closed
/// form (yield stress linear in ε̄ᵖ at the step's rate: 003 with β = 1, 019 without LC2/LC3, 024
/// with SIGY/ETAN; VP = 0) and no back stress.
bool ClosedFormReturn(const MatParams& p) {
  return p.plastic() && !(p.vp > 0.5) && !p.lc_E_rate && !p.lc_Et_rate && !p.lc_stress && p.lc_rate_scale == nullptr &&
         !p.kinematic();
}

/// EvalCurve on the lanes (the same arithmetic: the segment index is the count of abscissae ≤ x,
/// which is std::upper_bound's position in a sorted curve).
[[gnu::always_inline]] inline void EvalCurveLanes(const Curve& c, const double (&x)[W], double (&y)[W]) {
  const std::size_t n = c.x.size();
  if (n < 2) {
    for (int l = 0; l < W; ++l) y[l] = n == 0 ? 0.0 : c.y[0];
    return;
  }
  const double* cx = c.x.data();
  const double* cy = c.y.data();
  const bool linear = c.extrapolate != Curve::Extrapolation::kConstant;
  const double s_lo = (cy[1] - cy[0]) / (cx[1] - cx[0]);
  const double s_hi = (cy[n - 1] - cy[n - 2]) / (cx[n - 1] - cx[n - 2]);
  alignas(64) int cnt[W];
  for (int l = 0; l < W; ++l) cnt[l] = 0;
  for (std::size_t k = 0; k < n; ++k)
    for (int l = 0; l < W; ++l) cnt[l] += static_cast<int>(cx[k] <= x[l]);
  for (int l = 0; l < W; ++l) {
    const std::size_t i = static_cast<std::size_t>(std::clamp(cnt[l], 1, static_cast<int>(n) - 1));
    const double w = (x[l] - cx[i - 1]) / (cx[i] - cx[i - 1]);
    const double mid = cy[i - 1] + w * (cy[i] - cy[i - 1]);
    const double lo = linear ? cy[0] + s_lo * (x[l] - cx[0]) : cy[0];
    const double hi = linear ? cy[n - 1] + s_hi * (x[l] - cx[n - 1]) : cy[n - 1];
    y[l] = x[l] <= cx[0] ? lo : (x[l] >= cx[n - 1] ? hi : mid);
  }
}

/// UpdateStressPlane for the lanes with full[l], on SIMD lanes: every lane runs the scalar
/// function's sequence — the 3-D update at the elastic guess of Δε_zz, the tolerance from it,
/// then secant steps from x₁ = x₀ − r₀/M until |σ_zz| ≤ tol or 20 steps — with UpdateStress3D's
/// closed-form return, the yield stress (a curve lookup) lane by lane; lanes that have converged
/// keep their state while the others iterate. `de[2]` holds the elastic guess on entry and the
/// converged Δε_zz on exit; `s` and the point states receive the result.
[[gnu::always_inline]] inline void PlaneReturnBatch(const MatParams& p, PointState* pts, int nip, std::size_t uk,
                                                    const int* full, double (&de)[6][W], double (&s)[6][W],
                                                    double dt) {
  const double lam = p.lambda, M = p.M(), G = p.G, g3 = 3.0 * G;
  const bool rate_curve = p.type == MaterialType::kStrainRatePlasticity;  // no LC2/LC3 (ClosedFormReturn)
  alignas(64) double s0[6][W], ep0[W], cs[6][W], cep[W], crate[W], res[6][W], rep[W], rrate[W], xe[W];
  alignas(64) double x0[W], x1[W], r0[W], tol[W], sy[W], H[W], q[W], xi[6][W];
  alignas(64) int done[W], el[W];
  for (int l = 0; l < W; ++l) {
    const PointState& ps = pts[static_cast<std::size_t>(l * nip) + uk];
    for (int j = 0; j < 6; ++j) s0[j][l] = ps.s[j];
    ep0[l] = ps.eps_p;
    done[l] = full[l] ? 0 : 1;
  }
  // UpdateStress3D at Δε_zz = x (the closed-form path), from the state at t_n
  // (always_inline: a lambda is not cloned with its function, so an outlined one would run in
  // the baseline ISA)
  const auto eval = [&](const double (&x)[W]) __attribute__((always_inline)) {
    alignas(64) double j2x2[W];
    lanes::ElasticTrial(s0, de, x, lam, G, dt, cs, crate);
    lanes::Deviator(cs, xi, j2x2);
#pragma GCC unroll 1  // (a loop this short is otherwise unrolled whole before it can be vectorised)
    for (int l = 0; l < W; ++l) {
      q[l] = std::sqrt(1.5 * j2x2[l]);
      el[l] = static_cast<int>(1.5 * j2x2[l] < p.yield_floor_sq) | static_cast<int>(q[l] < p.yield_floor);
    }
    if (rate_curve) {  // 019 with LC1 alone: σ_y = LC1(ε̄̇) + E_p ε̄ᵖ, H = E_p
      EvalCurveLanes(*p.lc_yield_rate, crate, sy);
      for (int l = 0; l < W; ++l) {
        sy[l] = sy[l] + p.Ep * ep0[l];
        H[l] = p.Ep;
      }
    } else {
      for (int l = 0; l < W; ++l) {  // the yield stress and hardening slope at the lane's rate
        if (el[l] || done[l]) {
          sy[l] = 0.0;
          H[l] = 0.0;
          continue;
        }
        sy[l] = YieldStress(p, ep0[l], crate[l]);
        if (p.type == MaterialType::kPlasticKinematic) H[l] = CowperSymonds(crate[l], p.cs_c, p.cs_p) * p.beta * p.Ep;
        else if (p.type == MaterialType::kStrainRatePlasticity) H[l] = p.Ep;
        else H[l] = CowperSymonds(crate[l], p.cs_c, p.cs_p) * p.Ep;
      }
    }
    for (int l = 0; l < W; ++l) {
      const bool yields = !el[l] && !(q[l] <= sy[l]);
      const double dp = (q[l] - sy[l]) / (g3 + H[l]);
      const double factor = 3.0 * G * dp / q[l];
      for (int j = 0; j < 6; ++j) cs[j][l] = yields ? cs[j][l] - factor * xi[j][l] : cs[j][l];
      cep[l] = yields ? ep0[l] + dp : ep0[l];
    }
  };
  const auto keep = [&](const double (&x)[W]) __attribute__((always_inline)) {  // the lanes still iterating take this evaluation
    for (int l = 0; l < W; ++l) {
      if (done[l]) continue;
      for (int j = 0; j < 6; ++j) res[j][l] = cs[j][l];
      rep[l] = cep[l];
      rrate[l] = crate[l];
      xe[l] = x[l];
    }
  };
  for (int l = 0; l < W; ++l) x0[l] = de[2][l];
  eval(x0);
  keep(x0);
  for (int l = 0; l < W; ++l) {
    tol[l] = 1e-9 * (std::abs(cs[0][l]) + std::abs(cs[1][l]) + std::abs(cs[3][l]) + 1e-30);
    r0[l] = cs[2][l];
    if (std::abs(r0[l]) <= tol[l]) done[l] = 1;
    x1[l] = x0[l] - r0[l] / M;
  }
  for (int it = 0; it < 20; ++it) {
    bool all = true;
    for (int l = 0; l < W; ++l) all = all && done[l];
    if (all) break;
    eval(x1);
    keep(x1);
    for (int l = 0; l < W; ++l) {
      if (done[l]) continue;
      const double r1 = cs[2][l];
      if (std::abs(r1) <= tol[l]) {
        done[l] = 1;
        continue;
      }
      const double slope = (r1 - r0[l]) / (x1[l] - x0[l]);
      const double x2 = (slope != 0.0 && std::isfinite(slope)) ? x1[l] - r1 / slope : x1[l] - r1 / M;
      x0[l] = x1[l];
      r0[l] = r1;
      x1[l] = x2;
    }
  }
  for (int l = 0; l < W; ++l) {
    if (!full[l]) continue;
    PointState& ps = pts[static_cast<std::size_t>(l * nip) + uk];
    res[2][l] = 0.0;
    for (int j = 0; j < 6; ++j) ps.s[j] = s[j][l] = res[j][l];
    ps.eps_p = rep[l];
    ps.rate = rrate[l];
    de[2][l] = xe[l];
  }
}

bool HasTriangle(const Index* cn) {
  for (int l = 0; l < W; ++l)
    if (cn[4 * l + 3] == cn[4 * l + 2]) return true;
  return false;
}

}  // namespace

UNDERRIDE_SIMD_CLONES
bool ShellStableStepBatch(const Engine& eng, const Block& b, std::size_t e0, double* dt) {
  const Index* cn = &b.conn[4 * e0];
  if (HasTriangle(cn)) return false;
  alignas(64) double X[4][3][W], e3[3][W], n3[W], c[W];
  lanes::GatherNodal(eng.x, cn, X);
  NormalOf(X, e3, n3);
  bool ok = true;
  for (int l = 0; l < W; ++l) ok = ok && n3[l] > 0.0;
  if (!ok) return false;
  BatchStableStep(b, e0, X, n3, c, dt);
  return true;
}

UNDERRIDE_SIMD_CLONES
bool ShellUpdateBatch(Engine& eng, Block& b, std::size_t e0, double dt, ElemStatus* status) {
  const Index* cn = &b.conn[4 * e0];
  if (HasTriangle(cn)) return false;  // ShellUpdate
  {  // the point states and slots of the batch after next, ahead of their in-place update
     // (measured: ≈ 15 % less time per element-cycle out of cache, docs/fe.md)
    const std::size_t ne = b.elem.size();
    const std::size_t ahead = e0 + 2 * W;
    if (ahead + W <= ne) {
      const char* p0 = reinterpret_cast<const char*>(&b.pts[ahead * static_cast<std::size_t>(b.nip)]);
      for (std::size_t o = 0; o < W * b.nip * sizeof(PointState); o += 64) __builtin_prefetch(p0 + o, 1, 3);
      const char* s0 = reinterpret_cast<const char*>(&eng.slot[6 * static_cast<std::size_t>(b.slot0[ahead])]);
      for (std::size_t o = 0; o < W * 24 * sizeof(double); o += 64) __builtin_prefetch(s0 + o, 1, 3);
    }
  }
  BatchFrame g;
  if (!MakeBatchFrame(eng, cn, g)) return false;  // degenerate: ShellUpdate reports it
  const auto& e1 = g.e1;
  const auto& e2 = g.e2;
  const auto& e3 = g.e3;
  const auto& xl = g.xl;
  const auto& yl = g.yl;
  const auto& A = g.A;
  alignas(64) double V[4][3][W], Wg[4][3][W];
  lanes::GatherNodal(eng.v, cn, V);
  lanes::GatherNodal(eng.w, cn, Wg);
  alignas(64) double vl[4][3][W], wl[4][3][W], B1[4][W], B2[4][W];
  for (int I = 0; I < 4; ++I)
    for (int l = 0; l < W; ++l) {
      vl[I][0][l] = V[I][0][l] * e1[0][l] + V[I][1][l] * e1[1][l] + V[I][2][l] * e1[2][l];
      vl[I][1][l] = V[I][0][l] * e2[0][l] + V[I][1][l] * e2[1][l] + V[I][2][l] * e2[2][l];
      vl[I][2][l] = V[I][0][l] * e3[0][l] + V[I][1][l] * e3[1][l] + V[I][2][l] * e3[2][l];
      wl[I][0][l] = Wg[I][0][l] * e1[0][l] + Wg[I][1][l] * e1[1][l] + Wg[I][2][l] * e1[2][l];
      wl[I][1][l] = Wg[I][0][l] * e2[0][l] + Wg[I][1][l] * e2[1][l] + Wg[I][2][l] * e2[2][l];
      wl[I][2][l] = Wg[I][0][l] * e3[0][l] + Wg[I][1][l] * e3[1][l] + Wg[I][2][l] * e3[2][l];
    }
  for (int l = 0; l < W; ++l) {
    const double i2a = 0.5 / A[l];
    B1[0][l] = (yl[1][l] - yl[3][l]) * i2a;
    B1[1][l] = (yl[2][l] - yl[0][l]) * i2a;
    B1[2][l] = (yl[3][l] - yl[1][l]) * i2a;
    B1[3][l] = (yl[0][l] - yl[2][l]) * i2a;
    B2[0][l] = (xl[3][l] - xl[1][l]) * i2a;
    B2[1][l] = (xl[0][l] - xl[2][l]) * i2a;
    B2[2][l] = (xl[1][l] - xl[3][l]) * i2a;
    B2[3][l] = (xl[2][l] - xl[0][l]) * i2a;
  }
  alignas(64) double dmx[W], dmy[W], dmxy2[W], kx[W], ky[W], kxy2[W], gxz[W], gyz[W];
  for (int l = 0; l < W; ++l) {
    dmx[l] = dmy[l] = dmxy2[l] = kx[l] = ky[l] = kxy2[l] = gxz[l] = gyz[l] = 0.0;
  }
  for (int I = 0; I < 4; ++I)
    for (int l = 0; l < W; ++l) {
      dmx[l] += B1[I][l] * vl[I][0][l];
      dmy[l] += B2[I][l] * vl[I][1][l];
      dmxy2[l] += B2[I][l] * vl[I][0][l] + B1[I][l] * vl[I][1][l];
      kx[l] += B1[I][l] * wl[I][1][l];
      ky[l] -= B2[I][l] * wl[I][0][l];
      kxy2[l] += B2[I][l] * wl[I][1][l] - B1[I][l] * wl[I][0][l];
      gxz[l] += B1[I][l] * vl[I][2][l] + 0.25 * wl[I][1][l];
      gyz[l] += B2[I][l] * vl[I][2][l] - 0.25 * wl[I][0][l];
    }

  // through-thickness points
  const MatParams& mp = b.mat;
  const bool plastic = mp.plastic();
  const bool vector_return = ClosedFormReturn(mp);
  const double lam = mp.lambda, M = mp.M(), G = mp.G, floor_sq = mp.yield_floor_sq;
  const int nip = b.nip;
  const double* gz = b.gauss_z.data();
  const double* gw = b.gauss_w.data();
  const double sf = b.shear_factor;
  alignas(64) double t_n[W], de_yz[W], de_zx[W], dzz[W];
  alignas(64) double nxx[W], nyy[W], nxy[W], mxx[W], myy[W], mxy[W], qx[W], qy[W];
  for (int l = 0; l < W; ++l) {
    t_n[l] = b.thick[e0 + static_cast<std::size_t>(l)];
    de_yz[l] = 0.5 * sf * gyz[l] * dt;
    de_zx[l] = 0.5 * sf * gxz[l] * dt;
    dzz[l] = nxx[l] = nyy[l] = nxy[l] = mxx[l] = myy[l] = mxy[l] = qx[l] = qy[l] = 0.0;
  }
  PointState* pts = &b.pts[e0 * static_cast<std::size_t>(nip)];
  for (int k = 0; k < nip; ++k) {
    const std::size_t uk = static_cast<std::size_t>(k);
    alignas(64) double z[W], wz[W], de[6][W], s[6][W], rate[W];
    alignas(64) int full[W];
    alignas(64) double sn[6][W];
    for (int l = 0; l < W; ++l) {
      const PointState& ps = pts[static_cast<std::size_t>(l * nip) + uk];
      for (int j = 0; j < 6; ++j) sn[j][l] = ps.s[j];
    }
    for (int l = 0; l < W; ++l) {
      z[l] = 0.5 * t_n[l] * gz[uk];
      wz[l] = 0.5 * t_n[l] * gw[uk];
      de[0][l] = (dmx[l] + z[l] * kx[l]) * dt;
      de[1][l] = (dmy[l] + z[l] * ky[l]) * dt;
      de[3][l] = 0.5 * (dmxy2[l] + z[l] * kxy2[l]) * dt;
      de[4][l] = de_yz[l];
      de[5][l] = de_zx[l];
      de[2][l] = -(lam * (de[0][l] + de[1][l]) + sn[2][l]) / M;  // UpdateStressPlane's elastic guess
    }
    lanes::ElasticTrial(sn, de, de[2], lam, G, dt, s, rate);
    if (plastic) {
      // UpdateStress3D's certainly-elastic exit, then UpdateStressPlane's σ_zz test
      alignas(64) double xi[6][W], j2x2[W];
      lanes::Deviator(s, xi, j2x2);
#pragma GCC unroll 1
      for (int l = 0; l < W; ++l) {
        const double tol = 1e-9 * (std::abs(s[0][l]) + std::abs(s[1][l]) + std::abs(s[3][l]) + 1e-30);
        // (a NaN takes the scalar path, as in UpdateStress3D)
        full[l] = static_cast<int>(!(1.5 * j2x2[l] < floor_sq)) | static_cast<int>(!(std::abs(s[2][l]) <= tol));
      }
    } else {
      for (int l = 0; l < W; ++l) full[l] = 0;
    }
    bool any_full = false;
    for (int l = 0; l < W; ++l) any_full = any_full || full[l] != 0;
    if (any_full && vector_return) {  // the closed-form return on the lanes, then the rest below
      PlaneReturnBatch(mp, pts, nip, uk, full, de, s, dt);
      for (int l = 0; l < W; ++l) full[l] = -full[l];  // −1: done
    }
    for (int l = 0; l < W; ++l) {
      PointState& ps = pts[static_cast<std::size_t>(l * nip) + uk];
      if (full[l] < 0) continue;
      if (full[l]) {  // may yield: the scalar return from the state at t_n
        double d[6] = {de[0][l], de[1][l], 0.0, de[3][l], de[4][l], de[5][l]};
        UpdateStressPlane(mp, ps, nullptr, d, dt);
        de[2][l] = d[2];
        for (int j = 0; j < 6; ++j) s[j][l] = ps.s[j];
      } else {
        s[2][l] = 0.0;
        for (int j = 0; j < 6; ++j) ps.s[j] = s[j][l];
        if (plastic) ps.rate = rate[l];
      }
    }
    for (int l = 0; l < W; ++l) {
      dzz[l] += wz[l] * de[2][l];
      nxx[l] += wz[l] * s[0][l];
      nyy[l] += wz[l] * s[1][l];
      nxy[l] += wz[l] * s[3][l];
      mxx[l] += wz[l] * z[l] * s[0][l];
      myy[l] += wz[l] * z[l] * s[1][l];
      mxy[l] += wz[l] * z[l] * s[3][l];
      qy[l] += wz[l] * s[4][l];
      qx[l] += wz[l] * s[5][l];
    }
  }

  // resultants → local nodal forces and moments
  alignas(64) double Fl[4][3][W], Ml[4][2][W], c[W], step[W], hg_before[W], msf[W];
  BatchStableStep(b, e0, g.X, g.n3, c, step);
  for (int I = 0; I < 4; ++I)
    for (int l = 0; l < W; ++l) {
      Fl[I][0][l] = A[l] * (B1[I][l] * nxx[l] + B2[I][l] * nxy[l]);
      Fl[I][1][l] = A[l] * (B2[I][l] * nyy[l] + B1[I][l] * nxy[l]);
      Fl[I][2][l] = A[l] * (B1[I][l] * qx[l] + B2[I][l] * qy[l]);
      Ml[I][0][l] = A[l] * (-B2[I][l] * myy[l] - B1[I][l] * mxy[l] - 0.25 * qy[l]);
      Ml[I][1][l] = A[l] * (B1[I][l] * mxx[l] + B2[I][l] * mxy[l] + 0.25 * qx[l]);
    }
  for (int l = 0; l < W; ++l) {
    const std::size_t e = e0 + static_cast<std::size_t>(l);
    hg_before[l] = b.e_hg[e];
    msf[l] = b.mass_factor.empty() ? 1.0 : b.mass_factor[e];
  }
  if (b.hg.active()) {
    const double h[4] = {1, -1, 1, -1};
    alignas(64) double gm[4][W], qd[5][W], Q[5][W], cf[5][W], pw[W], hx[W], hy[W], bb[W];
    for (int l = 0; l < W; ++l) hx[l] = hy[l] = bb[l] = 0.0;
    for (int I = 0; I < 4; ++I)
      for (int l = 0; l < W; ++l) {
        hx[l] += h[I] * xl[I][l];
        hy[l] += h[I] * yl[I][l];
      }
    for (int I = 0; I < 4; ++I)
      for (int l = 0; l < W; ++l) {
        gm[I][l] = h[I] - hx[l] * B1[I][l] - hy[l] * B2[I][l];
        bb[l] += B1[I][l] * B1[I][l] + B2[I][l] * B2[I][l];
      }
    for (int j = 0; j < 5; ++j)
      for (int l = 0; l < W; ++l) qd[j][l] = 0.0;
    for (int I = 0; I < 4; ++I)
      for (int l = 0; l < W; ++l) {
        qd[0][l] += gm[I][l] * wl[I][0][l];
        qd[1][l] += gm[I][l] * wl[I][1][l];
        qd[2][l] += gm[I][l] * vl[I][2][l];
        qd[3][l] += gm[I][l] * vl[I][0][l];
        qd[4][l] += gm[I][l] * vl[I][1][l];
      }
    const double qm = b.hg.qm;
    if (b.hg.stiffness()) {
      for (int l = 0; l < W; ++l) {
        const double t = t_n[l];
        const double cb = qm * mp.E * t * t * t * A[l] * bb[l] / 192.0;
        const double cz = qm * sf * mp.G * t * t * t * bb[l] / 12.0;
        const double cm = qm * mp.E * t * A[l] * bb[l] / 8.0;
        cf[0][l] = cb;
        cf[1][l] = cb;
        cf[2][l] = cz;
        cf[3][l] = cm;
        cf[4][l] = cm;
      }
    } else {
      for (int l = 0; l < W; ++l) {
        const double t = t_n[l];
        const double rho_s = mp.rho * msf[l];
        const double cm = qm * rho_s * c[l] * t * std::sqrt(A[l]) / 4.0;
        const double cb = qm * rho_s * c[l] * t * t * std::sqrt(A[l] * (t * t / 12.0 + A[l] / 6.0)) / 4.0;
        cf[0][l] = cb;
        cf[1][l] = cb;
        cf[2][l] = cm;
        cf[3][l] = cm;
        cf[4][l] = cm;
      }
    }
    double* hq = &b.hgq[5 * e0];
    alignas(64) double hq0[5][W], ehg[W];
    for (int l = 0; l < W; ++l) {
      for (int j = 0; j < 5; ++j) hq0[j][l] = hq[5 * l + j];
      ehg[l] = hg_before[l];
    }
    if (b.hg.stiffness()) {
      for (int j = 0; j < 5; ++j)
        for (int l = 0; l < W; ++l) Q[j][l] = hq0[j][l] + dt * cf[j][l] * qd[j][l];
    } else {
      for (int j = 0; j < 5; ++j)
        for (int l = 0; l < W; ++l) Q[j][l] = cf[j][l] * qd[j][l];
    }
    for (int l = 0; l < W; ++l) pw[l] = 0.0;
    for (int j = 0; j < 5; ++j)
      for (int l = 0; l < W; ++l) pw[l] += 0.5 * (hq0[j][l] + Q[j][l]) * qd[j][l];
    for (int l = 0; l < W; ++l) ehg[l] += dt * pw[l];
    for (int l = 0; l < W; ++l) {
      for (int j = 0; j < 5; ++j) hq[5 * l + j] = Q[j][l];
      b.e_hg[e0 + static_cast<std::size_t>(l)] = ehg[l];
    }
    for (int I = 0; I < 4; ++I)
      for (int l = 0; l < W; ++l) {
        Ml[I][0][l] += Q[0][l] * gm[I][l];
        Ml[I][1][l] += Q[1][l] * gm[I][l];
        Fl[I][2][l] += Q[2][l] * gm[I][l];
        Fl[I][0][l] += Q[3][l] * gm[I][l];
        Fl[I][1][l] += Q[4][l] * gm[I][l];
      }
  }
  if (b.thickness_update)
    for (int l = 0; l < W; ++l) {
      double& t = b.thick[e0 + static_cast<std::size_t>(l)];
      t *= (1.0 + dzz[l] / t);
    }
  // global forces and moments to the slots; internal energy as their work over the step
  double* out = &eng.slot[6 * static_cast<std::size_t>(b.slot0[e0])];  // the batch's slots are consecutive
  alignas(64) double old[4][6][W], fm[4][6][W], wn[W];
  for (int l = 0; l < W; ++l)
    for (int I = 0; I < 4; ++I)
      for (int j = 0; j < 6; ++j) old[I][j][l] = out[24 * l + 6 * I + j];
  for (int l = 0; l < W; ++l) wn[l] = 0.0;
  for (int I = 0; I < 4; ++I)
    for (int i = 0; i < 3; ++i)
      for (int l = 0; l < W; ++l) {
        const double f = Fl[I][0][l] * e1[i][l] + Fl[I][1][l] * e2[i][l] + Fl[I][2][l] * e3[i][l];
        const double mo = Ml[I][0][l] * e1[i][l] + Ml[I][1][l] * e2[i][l];
        wn[l] += 0.5 * (old[I][i][l] + f) * V[I][i][l] + 0.5 * (old[I][3 + i][l] + mo) * Wg[I][i][l];
        fm[I][i][l] = f;
        fm[I][3 + i][l] = mo;
      }
  for (int l = 0; l < W; ++l)
    for (int I = 0; I < 4; ++I)
      for (int j = 0; j < 6; ++j) out[24 * l + 6 * I + j] = fm[I][j][l];
  for (int l = 0; l < W; ++l) {
    const std::size_t e = e0 + static_cast<std::size_t>(l);
    b.e_int[e] += dt * wn[l] - (b.e_hg[e] - hg_before[l]);
    b.vol[e] = A[l];
    status[l] = ElemStatus{};
    status[l].dt = step[l];
    if (!std::isfinite(nxx[l] + nyy[l] + mxx[l] + Fl[0][0][l])) status[l].error = 2;
  }
  return true;
}

}  // namespace underride::fe::detail
