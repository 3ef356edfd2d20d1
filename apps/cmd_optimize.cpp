// underride optimize: constrained design optimisation of the guard (thesis eq 2.41, Table 3.3).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "cli.hpp"
#include "optim_report.hpp"
#include "underride/impact/impact_case.hpp"

namespace underride::app::cmd_optimize {

extern const char* const kSummary = "optimal guard design: min a1*mu_d + a2*mu_a + a3/mu_e s.t. mu_d<=q1, mu_a<=q2";
extern const char* const kUsage =
    "usage: underride optimize CASE.toml|--preset NAME --constraints Q1,Q2 [--solver NAME]\n"
    "                          [--weights A1,A2,A3] [--var KEY=LO:HI ...] [--scenarios FILE]\n"
    "                          [--start printed] [--starts N] [--max-iter N] [--stall N]\n"
    "                          [--restarts N] [--pulse-samples N]\n"
    "                          [--set K=V ...]\n"
    "                          [--json] [--out DIR] [--quiet]\n"
    "\n"
    "Minimises U = a1 mu_d + a2 mu_a + a3 / mu_e (eq 2.41) subject to mu_d <= Q1 and mu_a <= Q2\n"
    "over the design variables (default: the thesis's nine, xi_c n_c v_c p n_e v_e k11 k12 k_st),\n"
    "starting from the case's values, and prints the optimum next to the starting design.\n"
    "  --constraints Q1,Q2  limits; the thesis's sets 0.1,1.0  0.15,0.75  0.2,0.5 take their\n"
    "                       weights (MODEL.md 5), others a1 = 1/Q1, a2 = 1/Q2, a3 = 1.2; 'inf' drops one\n"
    "  --solver NAME        ipopt (default), nlopt_slsqp, nlopt_cobyla, nlopt_multistart, nlopt_isres\n"
    "  --var KEY=LO:HI      a design variable with bounds (repeatable; replaces the default set)\n"
    "  --scenarios FILE     robust design over several impacts (see docs/optimisation.md)\n"
    "  --start printed      start from Table 3.3's printed optimum of the matching thesis set\n"
    "  --stall N            ipopt: stop after N iterations without a better feasible design\n"
    "                       (default 25; 0 = run to convergence or --max-iter)\n"
    "  --restarts N         after an infeasible end, restart from the start moved into the box\n"
    "                       (default 2; 0 = none)\n"
    "  --pulse-samples N    mu_a <= q2 also at N times of the pulse (default 120; 0 = the\n"
    "                       maximum only; docs/optimisation.md says why)\n"
    "  --out DIR            write result.json and optimum.toml (the case with the optimal design)\n"
    "examples:\n"
    "  underride optimize --preset thesis-arbitrary --constraints 0.1,1.0\n"
    "  underride optimize --preset thesis-arbitrary --constraints 0.15,0.75 --solver nlopt_slsqp --json\n"
    "  underride optimize --preset thesis-arbitrary --constraints 0.2,0.5 --scenarios speeds.toml\n";

namespace {

std::vector<double> ParseList(const std::string& opt, const std::string& text, std::size_t count) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t pos = 0;
      const double v = item == "inf" ? std::numeric_limits<double>::infinity() : std::stod(item, &pos);
      if (item != "inf" && pos != item.size()) throw std::invalid_argument("trailing");
      out.push_back(v);
    } catch (const std::exception&) {
      throw UsageError(InputError::Detail{{"underride optimize", 0}, opt, "not a number list", "'" + text + "'",
                                          std::to_string(count) + " comma-separated numbers", ""});
    }
  }
  if (out.size() != count)
    throw UsageError(InputError::Detail{{"underride optimize", 0}, opt, "wrong number of values", "'" + text + "'",
                                        std::to_string(count) + " comma-separated numbers", ""});
  return out;
}

void PrintComparison(const optim::DesignResult& r, const std::string& model_name,
                     const optim::DesignPoint* printed) {
  std::printf("\n  %-28s %14s %14s", "design variable", "start", "optimum");
  if (printed) std::printf(" %18s", "Table 3.3 printed");
  std::printf("\n");
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::printf("  %-28s %14.5g %14.5g", r.names[i].c_str(), r.start.x[i], r.optimum.x[i]);
    if (printed) std::printf(" %18.5g", printed->x[i]);
    std::printf("\n");
  }
  const auto row = [&](const char* name, double a, double b, double c) {
    std::printf("  %-28s %14.5g %14.5g", name, a, b);
    if (printed) std::printf(" %18.5g", c);
    std::printf("\n");
  };
  const optim::DesignPoint empty;
  const optim::DesignPoint& pp = printed ? *printed : empty;
  std::printf("\n");
  row("objective U", r.start.objective, r.optimum.objective, pp.objective);
  row("mu_d (x_max / L)", r.start.mu_d, r.optimum.mu_d, pp.mu_d);
  row("mu_a (a_max / 32 g)", r.start.mu_a, r.optimum.mu_a, pp.mu_a);
  row("mu_e (damper energy / KE0)", r.start.mu_e, r.optimum.mu_e, pp.mu_e);
  if (r.optimum.scenarios.size() == 1) {
    const auto q = [](const optim::DesignPoint& d, const char* k) {
      return d.scenarios.empty() ? 0.0 : d.scenarios.front().performance.Quantity(k);
    };
    // The rigid car's deceleration, or the lumped car's body deceleration.
    const bool lumped = model_name == "lumped_impact";
    const char* accel = lumped ? "body_accel_peak_ms2" : "accel_peak_ms2";
    row("peak intrusion (m)", q(r.start, "intrusion_max_m"), q(r.optimum, "intrusion_max_m"),
        printed ? q(pp, "intrusion_max_m") : 0.0);
    row(lumped ? "peak body deceleration (m/s^2)" : "peak deceleration (m/s^2)", q(r.start, accel),
        q(r.optimum, accel), printed ? q(pp, accel) : 0.0);
    row("re-impacts", q(r.start, "num_reimpacts"), q(r.optimum, "num_reimpacts"),
        printed ? q(pp, "num_reimpacts") : 0.0);
  }
  std::printf("  %-28s %14s %14s", "constraints met", r.start.feasible ? "yes" : "no",
              r.optimum.feasible ? "yes" : "no");
  if (printed) std::printf(" %18s", printed->feasible ? "yes" : "no");
  std::printf("\n");
}

}  // namespace

int Run(Args& args) {
  const bool json = args.Flag("--json");
  const bool quiet = args.Flag("--quiet");
  const auto out_dir = args.Option("--out");
  const auto constraints = args.Option("--constraints");
  const std::string solver = args.Option("--solver").value_or(optim::DefaultSolverName());
  const auto weights = args.Option("--weights");
  const auto vars = args.Multi("--var");
  const auto scen = args.Option("--scenarios");
  const auto start = args.Option("--start");
  const auto starts = args.Number("--starts");
  const auto max_iter = args.Number("--max-iter");
  const auto stall = args.Number("--stall");
  const auto restarts = args.Number("--restarts");
  const auto pulse_samples = args.Number("--pulse-samples");
  const auto sets = args.Multi("--set");
  const std::string source = CaseSource(args);
  if (!constraints)
    throw UsageError(InputError::Detail{{"underride optimize", 0}, "--constraints", "missing option", "",
                                        "--constraints Q1,Q2", "e.g. --constraints 0.1,1.0 (thesis set 1)"});
  const auto q = ParseList("--constraints", *constraints, 2);
  (void)optim::MakeSolver(solver);  // unknown names fail before any work

  const optim::ModelCase mc = optim::LoadModelCase(source, sets);  // the model `underride impact` runs
  const CaseValues& base = mc.values;
  const optim::Evaluator& model = *mc.model;
  optim::DesignProblem problem;
  problem.variables = optim::DefaultDesignVariables();
  if (!vars.empty()) {
    problem.variables.clear();
    for (const auto& v : vars) problem.variables.push_back(optim::ParseVariableSpec(v, "--var"));
  }
  problem.limits = {q[0], q[1]};
  problem.weights = optim::DefaultWeights(q[0], q[1]);
  if (weights) {
    const auto a = ParseList("--weights", *weights, 3);
    problem.weights = {a[0], a[1], a[2]};
  }
  if (scen) {
    const auto set = optim::LoadScenarios(*scen, model.schema());
    problem.scenarios = set.scenarios;
    problem.aggregate = set.aggregate;
  }
  const int thesis_set = optim::FindThesisConstraintSet(q[0], q[1]);
  std::vector<double> x0;
  if (start) {
    if (*start != "printed" || thesis_set == 0)
      throw UsageError(InputError::Detail{{"underride optimize", 0}, "--start", "unknown start",
                                          "'" + *start + "'", "'printed' with one of the thesis's constraint sets",
                                          "the printed optima exist for 0.1,1.0  0.15,0.75  0.2,0.5"});
    const auto ts = optim::GetThesisConstraintSet(thesis_set);
    for (const auto& v : problem.variables) {
      double val = base.Number(v.key);
      for (const auto& [k, pv] : ts.printed_design)
        if (k == v.key) val = pv;
      x0.push_back(val);
    }
  }
  optim::SolverOptions opt;
  if (starts) opt.starts = static_cast<int>(*starts);
  if (max_iter) opt.max_iterations = static_cast<int>(*max_iter);
  if (stall) opt.stall_iterations = static_cast<int>(*stall);
  if (restarts) opt.restarts = static_cast<int>(*restarts);
  if (pulse_samples) problem.pulse_samples = static_cast<int>(*pulse_samples);
  opt.progress = MakeProgress(solver, !json && !quiet);
  if (!json && !quiet)
    std::printf("optimize: %s (%s), solver %s, q = (%g, %g), weights = (%g, %g, %g), %zu variables, %zu scenario(s)\n",
                source.c_str(), model.name().c_str(), solver.c_str(), q[0], q[1], problem.weights.intrusion,
                problem.weights.acceleration, problem.weights.energy, problem.variables.size(),
                std::max<std::size_t>(1, problem.scenarios.size()));
  std::fflush(stdout);  // the header before the progress lines on stderr

  const optim::DesignResult r = optim::OptimizeDesign(problem, base, model, solver, opt, x0);

  // The thesis's printed optimum evaluated by the same model (only for a matching set and the
  // default variables on a single scenario).
  std::optional<optim::DesignPoint> printed;
  if (thesis_set > 0 && model.name() == "rigid_impact") {
    const auto ts = optim::GetThesisConstraintSet(thesis_set);
    CaseValues pc = base;
    for (const auto& [k, v] : ts.printed_design) optim::SetCaseNumber(pc, k, v, "Table 3.3");
    optim::DesignNlp nlp(problem, pc, model);
    std::vector<double> px;
    for (const auto& v : problem.variables) px.push_back(pc.Number(v.key));
    printed = nlp.EvaluateDesign(px);
  }

  JsonWriter w;
  w.BeginObject();
  w.Field("status", optim::ToString(r.solver.status));
  w.Field("solver", r.solver.backend);
  w.Field("model", model.name());
  w.Field("backend_status", r.solver.backend_status);
  WritePointFields(w, r.names, r.optimum);
  w.Field("evaluations", static_cast<long long>(r.solver.evaluations));
  w.Field("iterations", r.solver.iterations);
  w.Field("wall_time_s", r.solver.wall_time_s);
  w.Key("constraints").BeginObject().Field("q1", q[0]).Field("q2", q[1]).EndObject();
  w.Key("weights").BeginArray().Value(problem.weights.intrusion).Value(problem.weights.acceleration)
      .Value(problem.weights.energy).EndArray();
  w.Key("start").BeginObject();
  WritePointFields(w, r.names, r.start);
  w.EndObject();
  if (printed) {
    w.Key("thesis_printed").BeginObject();
    w.Field("table", "Table 3.3, constraint set " + std::to_string(thesis_set));
    WritePointFields(w, r.names, *printed);
    w.EndObject();
  }
  w.EndObject();
  const std::string text = w.str() + "\n";

  if (out_dir) {
    MakeDirectory(*out_dir);
    WriteText((std::filesystem::path(*out_dir) / "result.json").string(), text);
    CaseValues oc = base;
    for (std::size_t i = 0; i < r.names.size(); ++i) optim::SetCaseNumber(oc, r.names[i], r.optimum.x[i], "optimum");
    WriteText((std::filesystem::path(*out_dir) / "optimum.toml").string(),
              "# optimum of 'underride optimize " + source + " --constraints " + *constraints + " --solver " +
                  solver + "' (" + optim::ToString(r.solver.status) + ")\n" + model.CaseToml(oc));
  }
  if (json) {
    std::fputs(text.c_str(), stdout);
  } else if (!quiet) {
    std::printf("  status: %s (%s), %d iterations, %ld model runs, %.3f s\n",
                optim::ToString(r.solver.status).c_str(), r.solver.backend_status.c_str(), r.solver.iterations,
                r.solver.evaluations, r.solver.wall_time_s);
    PrintComparison(r, model.name(), printed ? &*printed : nullptr);
    if (out_dir) std::printf("  results written to %s/\n", out_dir->c_str());
  }
  return 0;
}

}  // namespace underride::app::cmd_optimize
