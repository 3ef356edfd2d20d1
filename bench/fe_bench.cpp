// FE engine benchmark (not a test): time per element-cycle of the explicit loop for
//  - Belytschko–Tsay shells, material 19 (Table 4.1 rate curve), 5 through-thickness points,
//    elastic (shell) and cycling through yield (shellp);
//  - one-point hexes (Flanagan–Belytschko), material 24;
// on square meshes from 10³ to 10⁶ elements, 1 and 2 threads, plus bytes of engine state per
// element. Usage (see docs/fe.md):
//   build/bin/fe_bench [max_elements=1000000] [element_cycles=2e7] [threads=1,2] [rej|norej][,scalar][,twins] [kinds=shell,shellp,hex]
// (norej: RunOptions::step_rejection = false, to measure the cost of keeping the step undoable;
// scalar: RunOptions::batched_kernels = false, the one-element shell and hex kernels instead of the batched ones;
// twins: RunOptions::step_rejection_precheck = false, twin arrays for step rejection in every model;
// kinds: a comma list of shell, shellp, hex)
// Prints one CSV line per run: kind,elements,threads,cycles,ns_per_element_cycle (wall clock),
// cpu_ns_per_element_cycle (process CPU time / threads: less sensitive to a shared machine's
// load for one thread), bytes_per_element
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "underride/fe/mesh_gen.hpp"
#include "underride/fe/solver.hpp"

using namespace underride::fe;

namespace {

/// `plastic`: a velocity of 200 m/s in a pattern 4 elements long, so that the points go through
/// yield within a few cycles and keep cycling through it (the plastic return, not the elastic
/// exit, is what is timed); otherwise 20 m/s in the plate's first mode (elastic at these run
/// lengths: every point takes the elastic exit).
Model ShellModel(int n, bool plastic = false) {
  Model m;
  const Index lc = mesh::AddTable41Curve(m);
  const Index mat = mesh::AddMaterial(m, mesh::Mat19Steel(lc));
  const Index sec = mesh::AddSection(m, mesh::ShellSection(0.002, 5));
  const Index part = mesh::AddPart(m, sec, mat);
  const double L = 0.01 * n;  // 10 mm elements
  mesh::AddShellPlate(m, part, n, n, L, L);
  InitialVelocity iv;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const auto& x = m.nodes[i].x;
    InitialVelocity v;
    v.nodes = {static_cast<Index>(i)};
    const double k = plastic ? 2.0 * 3.14159 / 0.04 : 3.14159 / L;  // 0.04 m = 4 elements
    v.velocity = {0.0, 0.0, (plastic ? 200.0 : 20.0) * std::sin(k * x[0]) * std::sin(k * x[1])};
    m.initial_velocities.push_back(v);
  }
  Spc edge;
  edge.dof = {true, true, true, false, false, false};
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (i == 0 || j == 0 || i == n || j == n) edge.nodes.push_back(static_cast<Index>(i + (n + 1) * j));
  m.spcs.push_back(edge);
  m.controls.end_time = 1.0;
  m.output.glstat_dt = 1.0;  // sample only at the start: time the loop
  return m;
}

Model HexModel(int n, int nz) {
  Model m;
  const Material mat = mesh::Bilinear(7850.0, 200e9, 0.3, 250e6, 1e9);
  const Index mi = mesh::AddMaterial(m, mat);
  const Index sec = mesh::AddSection(m, mesh::SolidSection());
  const Index part = mesh::AddPart(m, sec, mi);
  const double h = 0.01;
  mesh::AddHexBrick(m, part, n, n, nz, h * n, h * n, h * nz);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const auto& x = m.nodes[i].x;
    InitialVelocity v;
    v.nodes = {static_cast<Index>(i)};
    v.velocity = {0.0, 0.0, 20.0 * std::sin(3.14159 * x[0] / (h * n)) * std::sin(3.14159 * x[1] / (h * n))};
    m.initial_velocities.push_back(v);
  }
  m.controls.end_time = 1.0;
  m.output.glstat_dt = 1.0;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const double max_el = argc > 1 ? std::atof(argv[1]) : 1e6;
  const double budget = argc > 2 ? std::atof(argv[2]) : 2e7;
  const std::string thr = argc > 3 ? argv[3] : "1,2";
  const std::string mode = argc > 4 ? argv[4] : "rej";
  const bool rejection = mode.find("norej") == std::string::npos;
  const bool batched = mode.find("scalar") == std::string::npos;
  const bool precheck = mode.find("twins") == std::string::npos;
  const std::string kinds = argc > 5 ? argv[5] : "shell,shellp,hex";  // shellp: the plastic shell case
  std::printf("kind,elements,threads,cycles,ns_per_element_cycle,cpu_ns_per_element_cycle,bytes_per_element\n");
  for (const char* kind : {"shell_mat19_nip5", "shellp_mat19_nip5_plastic", "hex_mat24"}) {
    const std::string name = std::string(kind).substr(0, std::string(kind).find('_'));
    if (("," + kinds + ",").find("," + name + ",") == std::string::npos) continue;
    for (double target : {1e3, 1e4, 1e5, 1e6}) {
      if (target > max_el * 1.0001) break;
      Model m;
      if (std::string(kind) == "hex_mat24") {
        const int n = static_cast<int>(std::lround(std::sqrt(target / 10.0)));
        m = HexModel(n, 10);
      } else {
        const int n = static_cast<int>(std::lround(std::sqrt(target)));
        m = ShellModel(n, name == "shellp");
      }
      const double ne = static_cast<double>(m.num_elements());
      for (int threads : {1, 2}) {
        if (thr.find(std::to_string(threads)) == std::string::npos) continue;
        RunOptions o;
        o.step_rejection = rejection;
        o.batched_kernels = batched;
        o.step_rejection_precheck = precheck;
        o.threads = threads;
        o.progress = 0;
        o.max_cycles = std::max(20L, static_cast<long>(budget / ne));
        o.energy_ratio_tolerance = 0.0;
        const RunResult r = Run(m, o);
        const double cpu_ns = 1e9 * r.summary.loop_cpu_time_s / (ne * static_cast<double>(r.summary.cycles) * threads);
        std::printf("%s,%.0f,%d,%ld,%.1f,%.1f,%.0f\n", kind, ne, threads, r.summary.cycles, r.summary.ns_per_element_cycle,
                    cpu_ns, static_cast<double>(r.summary.bytes_state) / ne);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
