// Two ways to the same bits: the batched shell and hex kernels (shell_batch.cpp, hex_batch.cpp)
// against the one-element kernels, and step rejection decided before the pass against twin arrays — whole runs must be
// identical bit for bit (energies, histories, final positions, stresses, strains, thicknesses).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "underride/fe/mesh_gen.hpp"
#include "underride/fe/solver.hpp"

using namespace underride::fe;

namespace {

/// Material 003 steel with isotropic hardening (β = 1) and Cowper–Symonds C = 40/s, P = 5.
Material Steel003(double yield, double tangent) {
  Material m = mesh::Bilinear(7850.0, 200e9, 0.3, yield, tangent);
  m.type = MaterialType::kPlasticKinematic;
  m.beta = 1.0;
  m.cs_c = 40.0;
  m.cs_p = 5.0;
  return m;
}

/// One initial velocity per node, v = f(x), in node order (f may draw random numbers).
template <class F>
void GiveEachNode(Model& m, F&& f) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    InitialVelocity v;
    v.nodes = {static_cast<Index>(i)};
    v.velocity = f(m.nodes[i].x);
    m.initial_velocities.push_back(v);
  }
}

/// End time, DT2MS (0: no mass scaling), glstat and nodout every `sample`, the history nodes.
void SetRun(Model& m, double end_time, double dt2ms, double sample, std::vector<Index> history) {
  m.controls.end_time = end_time;
  m.controls.dt2ms = dt2ms;
  m.output.glstat_dt = sample;
  m.output.nodout_dt = sample;
  m.output.history_nodes = std::move(history);
}

/// Three distorted, warped plates with every kind of element the batch sees and hands back:
/// part 1 material 19 (Table 4.1 rate curve) with stiffness hourglass control (IHQ 4), 7 × 9
/// elements (not a multiple of the 8 lanes), three of them triangles; part 2 piecewise-linear
/// plasticity with viscous hourglass control (IHQ 1), 5 × 5; part 3 material 003 with
/// Cowper–Symonds rate scaling, 4 × 4 (the lanes' yield stress: LC1 on the lanes for 019, one
/// lane at a time for the others). Edges held, a fast sinusoidal
/// initial velocity plus noise: the points yield within a few hundred cycles.
Model BatchModel(bool mass_scaling) {
  Model m;
  const Index lc = mesh::AddTable41Curve(m);
  const Index sec = mesh::AddSection(m, mesh::ShellSection(0.002, 5));
  const Index p1 = mesh::AddPart(m, sec, mesh::AddMaterial(m, mesh::Mat19Steel(lc)), mesh::AddHourglass(m, 4, 0.1));
  const Index p2 = mesh::AddPart(m, sec, mesh::AddMaterial(m, mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9)),
                                 mesh::AddHourglass(m, 1, 0.1));
  const Index p3 = mesh::AddPart(m, sec, mesh::AddMaterial(m, Steel003(250e6, 1e9)), mesh::AddHourglass(m, 4, 0.05));
  const Index a0 = mesh::AddShellPlate(m, p1, 7, 9, 0.07, 0.09);
  const std::size_t nshell1 = m.shells.size();
  const Index b0 = mesh::AddShellPlate(m, p2, 5, 5, 0.05, 0.05);
  for (std::size_t i = static_cast<std::size_t>(b0); i < m.nodes.size(); ++i) m.nodes[i].x[0] += 0.1;
  const Index c0 = mesh::AddShellPlate(m, p3, 4, 4, 0.04, 0.04);
  for (std::size_t i = static_cast<std::size_t>(c0); i < m.nodes.size(); ++i) m.nodes[i].x[1] += 0.1;
  for (const std::size_t k : {std::size_t{10}, std::size_t{24}, std::size_t{40}}) m.shells[k].n[3] = m.shells[k].n[2];
  REQUIRE(nshell1 == 63);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Node& nd : m.nodes) {
    nd.x[0] += 0.0015 * u(rng);
    nd.x[1] += 0.0015 * u(rng);
    nd.x[2] += 0.0008 * u(rng);
  }
  Spc edge;
  edge.dof = {true, true, true, false, false, false};
  const auto add_edges = [&](Index first, int nx, int ny) {
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        if (i == 0 || j == 0 || i == nx || j == ny) edge.nodes.push_back(first + i + (nx + 1) * j);
  };
  add_edges(a0, 7, 9);
  add_edges(b0, 5, 5);
  add_edges(c0, 4, 4);
  m.spcs.push_back(edge);
  GiveEachNode(m, [&](const Vec3& x) {
    return Vec3{2.0 * u(rng), 2.0 * u(rng), 60.0 * std::sin(40.0 * x[0]) * std::sin(35.0 * x[1]) + 5.0 * u(rng)};
  });
  SetRun(m, 4e-4, mass_scaling ? -1.2e-6 : 0.0, 2e-5, {5, 40, 95});
  return m;
}

/// A 6 × 6 plate (material 19) with a line of beams across it and a stiff spring on a diagonal;
/// the centre node is shot in its plane at 1500 m/s, so its elements shrink by more than the 10 %
/// margin of TSSFAC within a step and steps are rejected.
Model RejectionModel() {
  Model m;
  const Index lc = mesh::AddTable41Curve(m);
  const Index steel = mesh::AddMaterial(m, mesh::Mat19Steel(lc));
  const Index plate = mesh::AddPart(m, mesh::AddSection(m, mesh::ShellSection(0.002, 5)), steel);
  const Index beams = mesh::AddPart(m, mesh::AddSection(m, mesh::BoxBeamSection(0.02, 0.002, 4)),
                                    mesh::AddMaterial(m, mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9)));
  Material spring;
  spring.type = MaterialType::kSpringElastic;
  spring.stiffness = 2e6;
  const Index springs = mesh::AddPart(m, mesh::AddSection(m, mesh::DiscreteSection()), mesh::AddMaterial(m, spring));
  const Index n0 = mesh::AddShellPlate(m, plate, 6, 6, 0.06, 0.06);
  const auto id = [&](int i, int j) { return n0 + i + 7 * j; };
  for (int i = 0; i < 6; ++i) {
    BeamElement be;
    be.id = i + 1;
    be.part = beams;
    be.n = {id(i, 2), id(i + 1, 2), kNone};
    m.beams.push_back(be);
  }
  DiscreteElement d;
  d.id = 1;
  d.part = springs;
  d.n1 = id(1, 4);
  d.n2 = id(4, 5);
  m.discretes.push_back(d);
  Spc edge;
  edge.dof = {true, true, true, false, false, false};
  for (int j = 0; j <= 6; ++j)
    for (int i = 0; i <= 6; ++i)
      if (i == 0 || j == 0 || i == 6 || j == 6) edge.nodes.push_back(id(i, j));
  m.spcs.push_back(edge);
  InitialVelocity shot;
  shot.nodes = {id(3, 3)};
  shot.velocity = {1500.0, 300.0, 50.0};
  m.initial_velocities.push_back(shot);
  m.controls.end_time = 8e-6;
  m.output.glstat_dt = 1e-6;
  m.output.nodout_dt = 1e-6;
  m.output.history_nodes = {id(3, 3), id(2, 2)};
  return m;
}

/// Two distorted bricks of hexes thrown at a fixed wall (compression: bulk viscosity and its
/// share of the stable step): part 1 piecewise-linear plasticity with stiffness hourglass
/// control (IHQ 4), 5 × 4 × 3 = 60 hexes (not a multiple of the 8 lanes); part 2 material 003
/// with Cowper–Symonds, viscous hourglass control (IHQ 1), 3 × 3 × 3.
Model HexBatchModel(bool mass_scaling) {
  Model m;
  const Index sec = mesh::AddSection(m, mesh::SolidSection());
  const Index p1 = mesh::AddPart(m, sec, mesh::AddMaterial(m, mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9)),
                                 mesh::AddHourglass(m, 4, 0.1));
  const Index p2 = mesh::AddPart(m, sec, mesh::AddMaterial(m, Steel003(300e6, 2e9)), mesh::AddHourglass(m, 1, 0.1));
  mesh::AddHexBrick(m, p1, 5, 4, 3, 0.05, 0.04, 0.03, 0.001);
  const Index b0 = mesh::AddHexBrick(m, p2, 3, 3, 3, 0.03, 0.03, 0.03, 0.001);
  for (std::size_t i = static_cast<std::size_t>(b0); i < m.nodes.size(); ++i) m.nodes[i].x[1] += 0.06;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Node& nd : m.nodes)
    for (double& xc : nd.x) xc += 0.0012 * u(rng);
  mesh::AddFixedWall(m, {1.0, 0.0, 0.0}, {-0.001, 0.0, 0.0});
  GiveEachNode(m, [&](const Vec3&) { return Vec3{-150.0 + 10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng)}; });
  SetRun(m, 1.5e-4, mass_scaling ? -1.0e-6 : 0.0, 1e-5, {3, 50, 130});
  return m;
}

RunResult RunIt(const Model& m, bool batched, int threads, bool precheck = true) {
  RunOptions o;
  o.step_rejection_precheck = precheck;
  o.batched_kernels = batched;
  o.threads = threads;
  o.progress = 0;
  o.write_states = false;
  return Run(m, o);
}

template <class T>
void RequireSameBits(const std::vector<T>& a, const std::vector<T>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(std::memcmp(&a[i], &b[i], sizeof(T)) == 0);
}

template <class T>
void RequireSameBits(const std::vector<T>& a, const std::vector<T>& b);

void RequireSameRun(const RunResult& s, const RunResult& v) {
  REQUIRE(v.summary.cycles == s.summary.cycles);
  REQUIRE(v.summary.steps_rejected == s.summary.steps_rejected);
  for (std::size_t c = 0; c < s.energies.ColumnData().size(); ++c)
    RequireSameBits(*s.energies.ColumnData()[c], *v.energies.ColumnData()[c]);
  for (std::size_t c = 0; c < s.nodes.ColumnData().size(); ++c)
    RequireSameBits(*s.nodes.ColumnData()[c], *v.nodes.ColumnData()[c]);
  for (std::size_t c = 0; c < s.parts.ColumnData().size(); ++c)
    RequireSameBits(*s.parts.ColumnData()[c], *v.parts.ColumnData()[c]);
  RequireSameBits(s.final_state.displacement, v.final_state.displacement);
  RequireSameBits(s.final_state.velocity, v.final_state.velocity);
  RequireSameBits(s.final_state.shell_stress, v.final_state.shell_stress);
  RequireSameBits(s.final_state.shell_plastic_strain, v.final_state.shell_plastic_strain);
  RequireSameBits(s.final_state.shell_thickness, v.final_state.shell_thickness);
  RequireSameBits(s.final_state.beam_axial_force, v.final_state.beam_axial_force);
  RequireSameBits(s.final_state.solid_stress, v.final_state.solid_stress);
  RequireSameBits(s.final_state.solid_plastic_strain, v.final_state.solid_plastic_strain);
}

/// Runs m with step rejection decided before the pass and with twin arrays, batched and not, on
/// 1 and 2 threads: the twins must reject at least `min_rejected` steps, the pre-pass scheme
/// exactly the same ones, with less memory and the same bits everywhere.
void RequirePrecheckSameAsTwins(const Model& m, long min_rejected) {
  for (const bool batched : {true, false})
    for (const int threads : {1, 2}) {
      INFO("batched " << batched << ", threads " << threads);
      const RunResult twins = RunIt(m, batched, threads, false);
      const RunResult pre = RunIt(m, batched, threads, true);
      INFO(twins.summary.message);
      REQUIRE(twins.summary.normal());
      CHECK(twins.summary.steps_rejected >= min_rejected);
      CHECK(pre.summary.bytes_state < twins.summary.bytes_state);  // no element twins
      RequireSameRun(twins, pre);
    }
}

/// For mass scaling off and on, on 1 and 2 threads: runs make(mass_scaling) through the
/// one-element and the batched kernels, lets check(mass_scaling, one-element run) assert what
/// the run must exercise, and requires the same bits everywhere.
template <class Make, class Check>
void RequireBatchedSameAsOneElement(Make make, Check check) {
  for (const bool ms : {false, true}) {
    const Model m = make(ms);
    for (const int threads : {1, 2}) {
      INFO("mass scaling " << ms << ", threads " << threads);
      const RunResult s = RunIt(m, false, threads);
      const RunResult v = RunIt(m, true, threads);
      INFO(s.summary.message);
      REQUIRE(s.summary.normal());
      check(ms, s);
      RequireSameRun(s, v);
    }
  }
}

}  // namespace

TEST_CASE("step rejection decided before the pass = step rejection with twin arrays, bit for bit",
          "[fe][unit]") {
  // The pre-pass (StableStepPass) computes each element's step with the pass's own arithmetic,
  // so it must reject exactly the steps that the pass-then-undo scheme rejects, and leave
  // everything else the same: shells (batched and not), beams, a discrete spring.
  const Model m = RejectionModel();
  RequirePrecheckSameAsTwins(m, 3);
}

TEST_CASE("step rejection decided before the pass = with twin arrays, bit for bit: hexes", "[fe][unit]") {
  // A 40 × 6 × 6 hex bar at 2000 m/s into a fixed wall: the bulk viscosity of the crushed end
  // collapses its elements' limit within a step. The pre-pass computes the hexes' steps
  // (HexStableStep, with the strain rate of v_{n+½}) as the pass will.
  Model m;
  const Index part = mesh::AddPart(m, mesh::AddSection(m, mesh::SolidSection()),
                                   mesh::AddMaterial(m, mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9)));
  mesh::AddHexBrick(m, part, 40, 6, 6, 0.2, 0.03, 0.03, 0.0005);
  mesh::MoveAllNodes(m, {-2000.0, 0.0, 0.0});
  mesh::AddFixedWall(m, {1.0, 0.0, 0.0});
  m.controls.end_time = 1e-5;
  m.output.glstat_dt = 5e-7;
  RequirePrecheckSameAsTwins(m, 1);
}

TEST_CASE("batched shell kernel = one-element kernel bit for bit (plastic, triangles, both hourglass forms)",
        "[fe][unit]") {
  RequireBatchedSameAsOneElement(BatchModel, [](bool ms, const RunResult& s) {
    // the run must exercise the hand-back paths: points that yield (scalar return inside the
    // batch), hourglass energy of both parts, mass added (ms)
    double ep_max = 0.0;
    for (const double ep : s.final_state.shell_plastic_strain) ep_max = std::max(ep_max, ep);
    CHECK(ep_max > 1e-3);
    double ep_003 = 0.0;  // part 3: the last 16 shells
    for (std::size_t k = s.final_state.shell_plastic_strain.size() - 16; k < s.final_state.shell_plastic_strain.size(); ++k)
      ep_003 = std::max(ep_003, s.final_state.shell_plastic_strain[k]);
    CHECK(ep_003 > 1e-4);
    CHECK(s.summary.hourglass_energy_final > 0.0);
    if (ms) CHECK(s.summary.added_mass > 0.0);
  });
}

TEST_CASE("batched hex kernel = one-element kernel bit for bit (plastic, compression, both hourglass forms)",
        "[fe][unit]") {
  RequireBatchedSameAsOneElement(HexBatchModel, [](bool ms, const RunResult& s) {
    double ep1 = 0.0, ep2 = 0.0;  // both parts yield (the scalar update inside the batch)
    for (std::size_t k = 0; k < 60; ++k) ep1 = std::max(ep1, s.final_state.solid_plastic_strain[k]);
    for (std::size_t k = 60; k < 87; ++k) ep2 = std::max(ep2, s.final_state.solid_plastic_strain[k]);
    CHECK(ep1 > 1e-3);
    CHECK(ep2 > 1e-3);
    CHECK(s.summary.hourglass_energy_final > 0.0);
    if (ms) CHECK(s.summary.added_mass > 0.0);
  });
}
