// Validation: 1-D elastic wave in a bar of hexes striking a fixed rigid wall (closed form).
//
// A bar of length L moving at v₀ toward a fixed rigid wall, with ν = 0 so that uniaxial stress
// and uniaxial strain coincide and 1-D theory is exact (no lateral inertia):
//   wave speed c₀ = √(E/ρ); behind the front σ = ρ c₀ v₀ (compressive), so the wall force is
//   F = ρ c₀ v₀ A; the front reaches the free end at L/c₀, the unloading wave returns at 2L/c₀,
//   when the bar leaves the wall at −v₀ everywhere (coefficient of restitution 1).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "underride/fe/mesh_gen.hpp"
#include "underride/fe/solver.hpp"

using namespace underride::fe;

namespace {

struct Bar {
  Model m;
  double L{1.0}, a{0.02}, rho{7850.0}, E{200e9}, v0{10.0};
  Index tip{kNone};
};

/// `bulk_viscosity` false: pure central difference (conservative); true: LS-DYNA's default
/// Q1 = 1.5, Q2 = 0.06, which smears and dissipates the step front.
Bar MakeBar(int nx, bool bulk_viscosity) {
  Bar b;
  Model& m = b.m;
  const Index mat = mesh::AddMaterial(m, mesh::Elastic(b.rho, b.E, 0.0));
  const Index sec = mesh::AddSection(m, mesh::SolidSection());
  const Index part = mesh::AddPart(m, sec, mat);
  mesh::AddHexBrick(m, part, nx, 1, 1, b.L, b.a, b.a);
  mesh::MoveAllNodes(m, {-b.v0, 0.0, 0.0});
  RigidWall w;
  w.id = 1;
  w.point = {0.0, 0.0, 0.0};
  w.normal = {1.0, 0.0, 0.0};
  m.rigid_walls.push_back(w);
  b.tip = static_cast<Index>(nx);  // node (nx, 0, 0): the free end
  m.output.history_nodes = {b.tip};
  if (!bulk_viscosity) {
    m.controls.bulk_q1 = 0.0;
    m.controls.bulk_q2 = 0.0;
  }
  m.controls.end_time = 3.0 * b.L / std::sqrt(b.E / b.rho);
  m.output.glstat_dt = m.controls.end_time / 600.0;
  return b;
}

}  // namespace

TEST_CASE("hex bar on a rigid wall: wave speed, stress rho*c0*v0, restitution 1 (1-D closed form)",
          "[fe][validation][wave]") {
  const bool q = GENERATE(false, true);
  INFO("bulk viscosity " << q);
  Bar b = MakeBar(100, q);
  const double c0 = std::sqrt(b.E / b.rho);
  const double A = b.a * b.a;
  const RunResult r = Run(b.m);
  INFO(r.summary.message);
  REQUIRE(r.summary.normal());
  const WallHistory& w = r.walls;
  // Plateau of the wall force between 0.2·(2L/c₀) and 0.8·(2L/c₀): mean within 1 % of ρc₀v₀A
  // (central difference with bulk viscosity rings around the plateau; the mean over the plateau
  // has no systematic error beyond the lumped end-node mass, ~1/(2·100)).
  const double t_contact = 2.0 * b.L / c0;
  double sum = 0.0;
  int n = 0;
  double t_sep = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w.time[i] > 0.2 * t_contact && w.time[i] < 0.8 * t_contact) {
      sum += w.normal[i];
      ++n;
    }
    if (w.normal[i] > 0.0) t_sep = w.time[i];
  }
  REQUIRE(n > 10);
  const double F_ref = b.rho * c0 * b.v0 * A;  // 158.5 kN
  CHECK(sum / n == Approx(F_ref).epsilon(0.01));
  // Contact ends at 2L/c₀: within 2 % (the release is spread over a few elements).
  CHECK(t_sep == Approx(t_contact).epsilon(0.02));
  // Wave speed: the free end starts to move (velocity drops to half of v₀ … the front arrives)
  // at L/c₀. The tip velocity stays at −v₀ until the front arrives; find when it first reaches
  // 0 (−v₀ + 2v₀·½ for the reflected front at the free end).
  const NodeHistory& nh = r.nodes;
  double t_front = 0.0;
  for (std::size_t i = 0; i < nh.size(); ++i)
    if (nh.vx[i] > -0.0 * b.v0 + 0.0 - 1e-9 && nh.time[i] > 0.0) {
      t_front = nh.time[i];
      break;
    }
  CHECK(t_front == Approx(b.L / c0).epsilon(0.03));
  // Restitution: mean bar velocity after separation = +v₀. Without bulk viscosity within 1 %
  // (the only loss is the end node's ½ m v₀² = 1/(2·100) of the KE, plus dispersion ringing that
  // stays in the bar); with the default bulk viscosity the front is smeared and ~2 % of the
  // momentum is lost (bound 3 %).
  const PartHistory& p = r.parts;
  const double v_end = p.vx.back();
  CHECK(v_end / b.v0 == Approx(1.0).epsilon(q ? 0.03 : 0.01));
  // Energy balance: |energy ratio − 1| < 1 % throughout (the rigid-wall column holds what the
  // kinematic wall constraint removes).
  CHECK(r.summary.energy_ratio_min > 0.99);
  CHECK(r.summary.energy_ratio_max < 1.01);
}

TEST_CASE("hex bar: wave stress converges with mesh refinement", "[fe][validation][wave][convergence]") {
  // The energy taken by the kinematic wall constraint is the end nodes' ½ m v₀², i.e.
  // 1/(2 nx) of the kinetic energy: first order in the element size.
  auto loss = [](int nx) {
    Bar b = MakeBar(nx, false);
    const RunResult r = Run(b.m);
    const double ke0 = r.energies.kinetic.front();
    return r.energies.rigidwall.back() / ke0;
  };
  const double l1 = loss(40), l2 = loss(80);
  CHECK(l1 == Approx(1.0 / 80.0).epsilon(0.02));
  CHECK(l2 == Approx(1.0 / 160.0).epsilon(0.02));
}

TEST_CASE("beam bar on a rigid wall: wave speed, stress rho*c0*v0, restitution 1 (1-D closed form)",
          "[fe][validation][wave][beam]") {
  // The same 1-D problem with 100 co-rotational beams (box section 60 × 60 × 5 mm, the guard's
  // tube): axial waves travel at c₀ = √(E/ρ) whatever ν, the wall force is ρ c₀ v₀ A (A the
  // integrated section area), contact lasts 2L/c₀, the bar leaves at +v₀ (no bulk viscosity in
  // beams: pure central difference, 1 % on the momentum; the wall takes the end node's ½mv₀²).
  Model m;
  const double L = 1.0, rho = 7850.0, E = 200e9, v0 = 10.0;
  const Index mat = mesh::AddMaterial(m, mesh::Elastic(rho, E, 0.3));
  const Index part = mesh::AddPart(m, mesh::AddSection(m, mesh::BoxBeamSection(0.06, 0.005, 3)), mat);
  const int n = 100;
  mesh::AddBeamLine(m, part, n, L);
  InitialVelocity iv;
  for (int i = 0; i <= n; ++i) iv.nodes.push_back(i);
  iv.velocity = {-v0, 0.0, 0.0};
  m.initial_velocities.push_back(iv);
  RigidWall w;
  w.id = 1;
  w.normal = {1.0, 0.0, 0.0};
  m.rigid_walls.push_back(w);
  const double c0 = std::sqrt(E / rho);
  m.controls.end_time = 3.0 * L / c0;
  m.output.glstat_dt = m.controls.end_time / 600.0;
  m.output.history_nodes = {n};
  const RunResult r = Run(m);
  INFO(r.summary.message);
  REQUIRE(r.summary.normal());
  // box area by thin walls at mid-lines: 2·(0.06·0.005) + 2·(0.05·0.005) = 1.1e-3 m²
  const double A = 2.0 * 0.06 * 0.005 + 2.0 * 0.05 * 0.005;
  const double t_contact = 2.0 * L / c0;
  double sum = 0.0, t_sep = 0.0;
  int cnt = 0;
  for (std::size_t i = 0; i < r.walls.size(); ++i) {
    if (r.walls.time[i] > 0.2 * t_contact && r.walls.time[i] < 0.8 * t_contact) {
      sum += r.walls.normal[i];
      ++cnt;
    }
    if (r.walls.normal[i] > 0.0) t_sep = r.walls.time[i];
  }
  REQUIRE(cnt > 10);
  CHECK(sum / cnt == Approx(rho * c0 * v0 * A).epsilon(0.01));
  CHECK(t_sep == Approx(t_contact).epsilon(0.02));
  double t_front = 0.0;
  for (std::size_t i = 0; i < r.nodes.size(); ++i)
    if (r.nodes.vx[i] > -1e-9 && r.nodes.time[i] > 0.0) {
      t_front = r.nodes.time[i];
      break;
    }
  CHECK(t_front == Approx(L / c0).epsilon(0.03));
  CHECK(r.parts.vx.back() / v0 == Approx(1.0).epsilon(0.01));
  CHECK(r.summary.energy_ratio_min > 0.99);
  CHECK(r.summary.energy_ratio_max < 1.01);
}

TEST_CASE("box beam torsion: Saint-Venant (Bredt) J, not the polar moment (torsional oscillator)",
          "[fe][validation][beam]") {
  // One 1 m box beam (60 × 60 × 5 mm steel), node 1 clamped, node 2 free to twist only, given
  // ω₀ = 1 rad/s about the axis: a torsional oscillator with k = G J/l and the node's lumped
  // rotational inertia I = m_n (l²/8 + (I_y + I_z)/A), m_n = ρ A l/2 (the engine's lumping, the
  // mid-line section: A = 2·60·5 + 2·50·5 mm², I_y = I_z = 2·5·60³/12 + 2·50·5·27.5² mm⁴). The kinetic
  // energy first vanishes at T/4 = (π/2)√(I l/(G J)). Bredt's J = 4A_m² t/s_m = t (b − t)³ for the
  // square box (8.32e-7 m⁴); the fibres' shear-corrected polar moment κ Σ w r² (9.30e-7 m⁴, the
  // engine before) shortened T/4 by 5.4 %.
  // Tolerance 1 %: the first KE minimum is interpolated between step samples (below) and the
  // central difference at ωΔt ≈ 0.06 shifts the period by 0.02 %.
  Model m;
  const double l = 1.0, rho = 7850.0, E = 200e9, nu = 0.3;
  const Index mat = mesh::AddMaterial(m, mesh::Elastic(rho, E, nu));
  const Index part = mesh::AddPart(m, mesh::AddSection(m, mesh::BoxBeamSection(0.06, 0.005, 3)), mat);
  mesh::AddBeamLine(m, part, 1, l);
  Spc clamp;
  clamp.nodes = {0};
  clamp.dof = {true, true, true, true, true, true};
  Spc twist_only;
  twist_only.nodes = {1};
  twist_only.dof = {true, true, true, false, true, true};
  m.spcs = {clamp, twist_only};
  InitialVelocity iv;
  iv.nodes = {1};
  iv.omega = {1.0, 0.0, 0.0};
  iv.center = {l, 0.0, 0.0};
  m.initial_velocities.push_back(iv);
  const double A = 2 * 0.06 * 0.005 + 2 * 0.05 * 0.005;
  const double Iy = 2 * 0.005 * std::pow(0.06, 3) / 12.0 + 2 * 0.05 * 0.005 * 0.0275 * 0.0275;
  const double I = rho * A * l / 2.0 * (l * l / 8.0 + 2.0 * Iy / A);
  const double J = 0.005 * std::pow(0.055, 3), G = E / (2.0 * (1.0 + nu));
  const double quarter = 0.5 * std::numbers::pi * std::sqrt(I * l / (G * J));
  m.controls.end_time = 2.0 * quarter;
  m.output.glstat_dt = quarter / 200.0;
  const RunResult r = Run(m);
  REQUIRE(r.summary.normal());
  // first minimum of the sampled KE, refined by the parabola through it and its neighbours
  // (KE ∝ sin²ω(t − T/4) is quadratic about its zero; samples are one step, Δt ≈ T/100, apart)
  std::size_t k = 1;
  while (k + 1 < r.energies.size() && r.energies.kinetic[k + 1] < r.energies.kinetic[k]) ++k;
  REQUIRE(k + 1 < r.energies.size());
  const double t0 = r.energies.time[k - 1], t1 = r.energies.time[k], t2 = r.energies.time[k + 1];
  const double e0 = r.energies.kinetic[k - 1], e1 = r.energies.kinetic[k], e2 = r.energies.kinetic[k + 1];
  const double num = (t1 - t0) * (t1 - t0) * (e1 - e2) - (t1 - t2) * (t1 - t2) * (e1 - e0);
  const double den = (t1 - t0) * (e1 - e2) - (t1 - t2) * (e1 - e0);
  const double t_min = t1 - 0.5 * num / den;
  INFO("first KE minimum at " << t_min << " s (sample " << t1 << " s), expected " << quarter << " s");
  CHECK(t_min == Approx(quarter).epsilon(0.01));
  CHECK(e1 < 0.01 * r.energies.kinetic.front());
  CHECK(r.summary.energy_ratio_max < 1.001);
}
