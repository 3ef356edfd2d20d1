// underride pareto: the epsilon-constraint front of peak acceleration against allowed intrusion.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "optim_report.hpp"
#include "underride/common/csv.hpp"
#include "underride/impact/impact_case.hpp"
#include "underride/lumped/lumped_impact.hpp"

namespace underride::app::cmd_pareto {

extern const char* const kSummary = "Pareto front: min peak acceleration for each allowed intrusion (Fig 3.28)";
extern const char* const kUsage =
    "usage: underride pareto CASE.toml|--preset NAME [--mu-d LIST | --range MIN:MAX:N]\n"
    "                        [--solver NAME] [--var KEY=LO:HI ...] [--set K=V ...]\n"
    "                        [--out DIR] [--plot[=FILE.png]] [--json] [--quiet]\n"
    "\n"
    "Epsilon-constraint sweep: for each allowed normalised intrusion eps, minimise mu_a subject to\n"
    "mu_d <= eps over the design variables (default: the thesis's nine), each solve warm-started\n"
    "from the previous optimum. Prints intrusion, peak deceleration and the closed-form bound\n"
    "a >= v1^2 / (2 x_max) of a constant-deceleration stop (v1: car speed after the plastic impact).\n"
    "  --mu-d LIST      comma-separated eps values (mu_d = x_max / L)\n"
    "  --range A:B:N    N values from A to B (default 0.07:0.21:8)\n"
    "  --solver NAME    default nlopt_slsqp (fastest here); any of 'underride optimize --help'\n"
    "  --out DIR        write pareto.csv (and pareto.png with --plot)\n"
    "examples:\n"
    "  underride pareto --preset thesis-arbitrary --out pareto --plot\n"
    "  underride pareto --preset thesis-arbitrary --mu-d 0.1,0.133,0.2 --json\n";

namespace {

std::vector<double> ParseNumbers(const std::string& opt, const std::string& text, char sep) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, sep)) {
    try {
      std::size_t pos = 0;
      out.push_back(std::stod(item, &pos));
      if (pos != item.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw UsageError(InputError::Detail{{"underride pareto", 0}, opt, "not a number list", "'" + text + "'",
                                          "numbers separated by '" + std::string(1, sep) + "'", ""});
    }
  }
  return out;
}

}  // namespace

int Run(Args& args) {
  const bool json = args.Flag("--json");
  const bool quiet = args.Flag("--quiet");
  const auto out_dir = args.Option("--out");
  const auto plot = args.OptionalValue("--plot");
  const auto mu_d = args.Option("--mu-d");
  const auto range = args.Option("--range");
  const std::string solver = args.Option("--solver").value_or("nlopt_slsqp");
  const auto vars = args.Multi("--var");
  const auto sets = args.Multi("--set");
  const std::string source = CaseSource(args);
  (void)optim::MakeSolver(solver);
  if (mu_d && range)
    throw UsageError(InputError::Detail{{"underride pareto", 0}, "--mu-d", "give --mu-d or --range, not both", "", "", ""});
  std::vector<double> eps;
  if (mu_d) {
    eps = ParseNumbers("--mu-d", *mu_d, ',');
  } else {
    const auto r = ParseNumbers("--range", range.value_or("0.07:0.21:8"), ':');
    if (r.size() != 3 || !(r[2] >= 2) || std::floor(r[2]) != r[2] || !(r[0] < r[1]))
      throw UsageError(InputError::Detail{{"underride pareto", 0}, "--range", "invalid range",
                                          "'" + range.value_or("") + "'", "MIN:MAX:N with MIN < MAX, N >= 2", ""});
    const int n = static_cast<int>(r[2]);
    for (int i = 0; i < n; ++i) eps.push_back(r[0] + (r[1] - r[0]) * i / (n - 1));
  }
  const optim::ModelCase mc = optim::LoadModelCase(source, sets);  // the model `underride impact` runs
  const CaseValues& base = mc.values;
  const optim::Evaluator& model = *mc.model;
  // The work-energy bound a_max >= v1^2 / (2 x_max) holds for the rigid car (v1 after the plastic
  // impact, MODEL.md §3); a lumped car's body is not rigid, so its front has no such column.
  const bool rigid = model.name() == "rigid_impact";
  double v0 = 0.0, v1 = 0.0, wheelbase = 0.0;
  if (rigid) {
    const impact::ImpactCase c = impact::BuildImpactCase(base);
    const double mass = c.car.mass + c.guard.beam_mass + c.guard.arm_mass / 3.0;
    v0 = c.impact.speed;
    v1 = c.car.mass * c.impact.speed / mass;
    wheelbase = c.car.wheelbase;
  } else {
    const lumped::LumpedCase c = lumped::BuildLumpedCase(base);
    v0 = c.speed;
    wheelbase = c.car.wheelbase;
  }
  const char* accel_key = rigid ? "accel_peak_ms2" : "body_accel_peak_ms2";
  std::vector<optim::DesignVariable> variables = optim::DefaultDesignVariables();
  if (!vars.empty()) {
    variables.clear();
    for (const auto& v : vars) variables.push_back(optim::ParseVariableSpec(v, "--var"));
  }
  optim::SolverOptions opt;
  opt.progress = MakeProgress(solver, !json && !quiet);
  if (!json && !quiet)
    std::printf("pareto: %s (%s), solver %s, %zu points, %zu variables; v0 = %.3f m/s, v1 = %.3f m/s\n",
                source.c_str(), model.name().c_str(), solver.c_str(), eps.size(), variables.size(), v0, v1);
  std::fflush(stdout);
  std::size_t done = 0;
  const auto on_point = [&](const optim::ParetoPoint& p) {
    ++done;
    if (json || quiet) return;
    std::fprintf(stderr, "  point %zu/%zu: eps = %.4f -> mu_a = %.4f (%s, %.2f s)\n", done, eps.size(), p.epsilon,
                 p.result.optimum.mu_a, p.result.optimum.feasible ? "feasible" : "infeasible",
                 p.result.solver.wall_time_s);
  };
  const auto front = optim::SweepPareto(variables, eps, base, model, solver, opt, on_point);

  std::vector<std::string> names = {"epsilon", "intrusion_limit_m", "feasible", "mu_d", "mu_a", "mu_e",
                                    "intrusion_max_m", accel_key};
  if (rigid) names.emplace_back("bound_accel_ms2");
  names.insert(names.end(), {"evaluations", "wall_time_s"});
  for (const auto& v : variables) names.push_back(v.key);
  std::vector<std::vector<double>> cols(names.size());
  for (const auto& p : front) {
    const auto& o = p.result.optimum;
    const auto& perf = o.scenarios.front().performance;
    const double x = perf.Quantity("intrusion_max_m");
    std::vector<double> row = {p.epsilon, p.epsilon * wheelbase, o.feasible ? 1.0 : 0.0, o.mu_d, o.mu_a,
                               o.mu_e, x, perf.Quantity(accel_key)};
    if (rigid) row.push_back(x > 0 ? v1 * v1 / (2.0 * x) : 0.0);
    row.insert(row.end(), {static_cast<double>(p.result.solver.evaluations), p.result.solver.wall_time_s});
    for (double xv : o.x) row.push_back(xv);
    for (std::size_t k = 0; k < row.size(); ++k) cols[k].push_back(row[k]);
  }
  std::vector<const std::vector<double>*> ptrs;
  for (const auto& col : cols) ptrs.push_back(&col);

  std::string csv;
  if (out_dir) {
    MakeDirectory(*out_dir);
    csv = (std::filesystem::path(*out_dir) / "pareto.csv").string();
    WriteCsv(csv, names, ptrs);
  }
  if (plot) {
    const std::string png = PlotPath(plot, out_dir, "pareto.png");
    if (csv.empty()) {
      csv = (std::filesystem::temp_directory_path() / "underride_pareto.csv").string();
      WriteCsv(csv, names, ptrs);
    }
    RunPlot("optim_plot.py", {"pareto", csv, png, "epsilon-constraint front, " + source});
    if (!json && !quiet) std::printf("plot: %s\n", png.c_str());
  }
  if (json) {
    JsonWriter w;
    w.BeginObject().Field("solver", solver).Field("v1_ms", v1).Key("points").BeginArray();
    for (std::size_t i = 0; i < front.size(); ++i) {
      w.BeginObject();
      for (std::size_t k = 0; k < names.size(); ++k) w.Field(names[k], cols[k][i]);
      w.Field("status", optim::ToString(front[i].result.solver.status));
      w.EndObject();
    }
    w.EndArray().EndObject();
    std::fputs((w.str() + "\n").c_str(), stdout);
  } else if (!quiet) {
    std::printf("\n  %8s %10s %10s %12s %12s %8s %9s\n", "eps", "x_max (m)", "mu_a", "a_max m/s2",
                rigid ? "bound m/s2" : "", "mu_e", "feasible");
    for (std::size_t i = 0; i < front.size(); ++i) {
      std::printf("  %8.4f %10.4f %10.4f %12.2f ", cols[0][i], cols[6][i], cols[4][i], cols[7][i]);
      if (rigid) {
        std::printf("%12.2f", cols[8][i]);
      } else {
        std::printf("%12s", "");
      }
      std::printf(" %8.4f %9s\n", cols[5][i], cols[2][i] > 0.5 ? "yes" : "no");
    }
    if (out_dir) std::printf("  results written to %s/\n", out_dir->c_str());
  }
  return 0;
}

}  // namespace underride::app::cmd_pareto
