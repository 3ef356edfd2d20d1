// The batched shell kernel (shell_batch.cpp) against the one-element kernel: whole runs must be
// identical bit for bit — energies, histories, final positions, stresses, strains, thicknesses.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "underride/fe/mesh_gen.hpp"
#include "underride/fe/solver.hpp"

using namespace underride::fe;

namespace {

/// Two distorted, warped plates with every kind of element the batch sees and hands back:
/// part 1 material 19 (Table 4.1 rate curve) with stiffness hourglass control (IHQ 4), 7 × 9
/// elements (not a multiple of the 8 lanes), three of them triangles; part 2 piecewise-linear
/// plasticity with viscous hourglass control (IHQ 1), 5 × 5. Edges held, a fast sinusoidal
/// initial velocity plus noise: the points yield within a few hundred cycles.
Model BatchModel(bool mass_scaling) {
  Model m;
  const Index lc = mesh::AddTable41Curve(m);
  const Index sec = mesh::AddSection(m, mesh::ShellSection(0.002, 5));
  const Index p1 = mesh::AddPart(m, sec, mesh::AddMaterial(m, mesh::Mat19Steel(lc)), mesh::AddHourglass(m, 4, 0.1));
  const Index p2 = mesh::AddPart(m, sec, mesh::AddMaterial(m, mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9)),
                                 mesh::AddHourglass(m, 1, 0.1));
  const Index a0 = mesh::AddShellPlate(m, p1, 7, 9, 0.07, 0.09);
  const std::size_t nshell1 = m.shells.size();
  const Index b0 = mesh::AddShellPlate(m, p2, 5, 5, 0.05, 0.05);
  for (std::size_t i = static_cast<std::size_t>(b0); i < m.nodes.size(); ++i) m.nodes[i].x[0] += 0.1;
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
  m.spcs.push_back(edge);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    InitialVelocity v;
    v.nodes = {static_cast<Index>(i)};
    const double x = m.nodes[i].x[0], y = m.nodes[i].x[1];
    v.velocity = {2.0 * u(rng), 2.0 * u(rng), 60.0 * std::sin(40.0 * x) * std::sin(35.0 * y) + 5.0 * u(rng)};
    m.initial_velocities.push_back(v);
  }
  m.controls.end_time = 4e-4;
  if (mass_scaling) m.controls.dt2ms = -1.2e-6;
  m.output.glstat_dt = 2e-5;
  m.output.nodout_dt = 2e-5;
  m.output.history_nodes = {5, 40, 95};
  return m;
}

RunResult RunIt(const Model& m, bool batched, int threads) {
  RunOptions o;
  o.batched_shells = batched;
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

}  // namespace

TEST_CASE("batched shell kernel = one-element kernel bit for bit (plastic, triangles, both hourglass forms)",
          "[fe][unit]") {
  for (const bool ms : {false, true}) {
    const Model m = BatchModel(ms);
    for (const int threads : {1, 2}) {
      INFO("mass scaling " << ms << ", threads " << threads);
      const RunResult s = RunIt(m, false, threads);
      const RunResult v = RunIt(m, true, threads);
      REQUIRE(s.summary.normal());
      REQUIRE(v.summary.cycles == s.summary.cycles);
      // the run must exercise the hand-back paths: points that yield (scalar return inside the
      // batch), hourglass energy of both parts, mass added (ms)
      double ep_max = 0.0;
      for (const double ep : s.final_state.shell_plastic_strain) ep_max = std::max(ep_max, ep);
      CHECK(ep_max > 1e-3);
      CHECK(s.summary.hourglass_energy_final > 0.0);
      if (ms) CHECK(s.summary.added_mass > 0.0);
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
    }
  }
}
