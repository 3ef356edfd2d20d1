// underride fit: least-squares identification of model parameters from measured quantities.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "optim_report.hpp"
#include "underride/impact/impact_case.hpp"
#include "underride/optim/fit.hpp"

namespace underride::app::cmd_fit {

extern const char* const kSummary = "identify model parameters from measured quantities (least squares)";
extern const char* const kUsage =
    "usage: underride fit CASE.toml|--preset NAME --target FILE [--param KEY=LO:HI ...]\n"
    "                     [--set K=V ...] [--json] [--out DIR] [--quiet]\n"
    "\n"
    "Fits named case parameters (from the target file's [fit] table, or --param) so that the\n"
    "model's summary quantities match the targets (weighted least squares, projected\n"
    "Levenberg-Marquardt), and prints the fitted values, their standard errors, the residuals\n"
    "and the sensitivity of each fitted value to each measurement.\n"
    "  --target FILE     [fit] parameters/lower/upper and [targets.NAME] quantity, value, sigma\n"
    "                    and the measurement's case keys (docs/optimisation.md)\n"
    "  --param KEY=LO:HI a fitted parameter with bounds (repeatable; replaces the file's list)\n"
    "  --out DIR         write fit.json and fitted.toml (the case with the fitted values)\n"
    "examples:\n"
    "  underride fit --preset thesis-hil-damper --target data/references/thesis-hil/targets.toml\n";

int Run(Args& args) {
  const bool json = args.Flag("--json");
  const bool quiet = args.Flag("--quiet");
  const auto out_dir = args.Option("--out");
  const auto target = args.Option("--target");
  const auto params = args.Multi("--param");
  const auto sets = args.Multi("--set");
  const std::string source = CaseSource(args);
  if (!target)
    throw UsageError(InputError::Detail{{"underride fit", 0}, "--target", "missing option", "",
                                        "--target FILE", "see data/references/thesis-hil/targets.toml"});
  const optim::ModelCase mc = optim::LoadModelCase(source, sets);  // the model `underride impact` runs
  const CaseValues& base = mc.values;
  const optim::Evaluator& model = *mc.model;
  optim::FitProblem problem = optim::LoadFitProblem(*target, model.schema());
  if (!params.empty()) {
    problem.parameters.clear();
    for (const auto& p : params) problem.parameters.push_back(optim::ParseVariableSpec(p, "--param"));
  }
  if (problem.parameters.empty())
    throw UsageError(InputError::Detail{{*target, 0}, "fit.parameters", "no parameters to fit", "",
                                        "[fit] parameters = [...] in the file, or --param KEY=LO:HI", ""});
  if (!json && !quiet)
    std::printf("fit: %s against %s: %zu parameters, %zu targets\n", source.c_str(), target->c_str(),
                problem.parameters.size(), problem.targets.size());
  std::fflush(stdout);
  const optim::FitResult r = optim::FitParameters(problem, base, model);
  const std::size_t n = r.names.size(), m = r.residual_names.size();

  JsonWriter w;
  w.BeginObject();
  w.Field("status", optim::ToString(r.status));
  w.Field("model", model.name());
  w.Key("parameters").BeginObject();
  for (std::size_t i = 0; i < n; ++i) w.Field(r.names[i], r.values[i]);
  w.EndObject();
  w.Key("start").BeginObject();
  for (std::size_t i = 0; i < n; ++i) w.Field(r.names[i], r.start[i]);
  w.EndObject();
  w.Key("std_error").BeginObject();
  for (std::size_t i = 0; i < n; ++i) w.Field(r.names[i], r.std_error[i]);
  w.EndObject();
  w.Key("at_bound").BeginObject();
  for (std::size_t i = 0; i < n; ++i) w.Field(r.names[i], static_cast<bool>(r.at_bound[i]));
  w.EndObject();
  w.Key("residuals").BeginObject();
  for (std::size_t j = 0; j < m; ++j) w.Field(r.residual_names[j], r.residuals[j]);
  w.EndObject();
  w.Key("targets").BeginArray();
  {
    std::size_t j = 0;
    for (const auto& t : problem.targets) {
      const std::size_t k = t.history.empty() ? 1 : t.series.size();
      for (std::size_t s = 0; s < k; ++s, ++j) {
        w.BeginObject().Field("name", r.residual_names[j]);
        w.Field("quantity", t.history.empty() ? t.quantity : t.history);
        if (!t.history.empty()) w.Field("t", t.times[s]);
        w.Field("measured", r.measured[j]).Field("sigma", r.sigma[j]).Field("model", r.model[j]);
        w.Field("start_model", r.start_model[j]).Field("residual", r.residuals[j]).EndObject();
      }
    }
  }
  w.EndArray();
  w.Key("sensitivity").BeginObject();  // ∂p/∂ŷ
  for (std::size_t i = 0; i < n; ++i) {
    w.Key(r.names[i]).BeginObject();
    for (std::size_t j = 0; j < m; ++j) w.Field(r.residual_names[j], r.sensitivity[i * m + j]);
    w.EndObject();
  }
  w.EndObject();
  w.Key("elasticity").BeginObject();
  for (std::size_t i = 0; i < n; ++i) {
    w.Key(r.names[i]).BeginObject();
    for (std::size_t j = 0; j < m; ++j) w.Field(r.residual_names[j], r.elasticity[i * m + j]);
    w.EndObject();
  }
  w.EndObject();
  w.Field("cost", r.cost);
  w.Field("start_cost", r.start_cost);
  w.Field("iterations", r.iterations);
  w.Field("evaluations", static_cast<long long>(r.evaluations));
  w.Field("wall_time_s", r.wall_time_s);
  w.EndObject();
  const std::string text = w.str() + "\n";

  if (out_dir) {
    MakeDirectory(*out_dir);
    WriteText((std::filesystem::path(*out_dir) / "fit.json").string(), text);
    CaseValues fc = base;
    for (std::size_t i = 0; i < n; ++i) optim::SetCaseNumber(fc, r.names[i], r.values[i], "fit");
    WriteText((std::filesystem::path(*out_dir) / "fitted.toml").string(),
              "# fitted by 'underride fit " + source + " --target " + *target + "' (" + optim::ToString(r.status) +
                  ")\n" + model.CaseToml(fc));
  }
  if (json) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  if (quiet) return 0;
  std::printf("  status: %s after %d iterations, %ld model runs, %.2f s; cost 0.5*sum(r^2) %.4g -> %.4g\n",
              optim::ToString(r.status).c_str(), r.iterations, r.evaluations, r.wall_time_s, r.start_cost, r.cost);
  std::printf("\n  %-24s %14s %14s %14s\n", "parameter", "start", "fitted", "std. error");
  for (std::size_t i = 0; i < n; ++i)
    std::printf("  %-24s %14.5g %14.5g %14.3g%s\n", r.names[i].c_str(), r.start[i], r.values[i], r.std_error[i],
                r.at_bound[i] ? "  (at bound)" : "");
  // One row per scalar target; a history target is summarised by its RMS residual.
  std::printf("\n  %-16s %-26s %10s %10s %10s %9s\n", "target", "quantity", "measured", "start", "fitted",
              "residual");
  std::vector<std::string> row_names;
  std::vector<std::size_t> row_index;  // first residual of each row
  {
    std::size_t j = 0;
    for (const auto& t : problem.targets) {
      row_names.push_back(t.name);
      row_index.push_back(j);
      if (t.history.empty()) {
        std::printf("  %-16s %-26s %10.4g %10.4g %10.4g %9.3f\n", t.name.c_str(), t.quantity.c_str(), t.value,
                    r.start_model[j], r.model[j], r.residuals[j]);
        ++j;
      } else {
        double s0 = 0.0, s1 = 0.0;
        for (std::size_t k = 0; k < t.series.size(); ++k, ++j) {
          s0 += r.start_residuals[j] * r.start_residuals[j];
          s1 += r.residuals[j] * r.residuals[j];
        }
        const double nn = static_cast<double>(t.series.size());
        std::printf("  %-16s %-26s %10s %10.4g %10.4g %9s  (RMS residual, %zu samples)\n", t.name.c_str(),
                    ("history " + t.history).c_str(), "-", std::sqrt(s0 / nn), std::sqrt(s1 / nn), "",
                    t.series.size());
      }
    }
  }
  std::printf("\n  elasticity (%% change of the fitted value per %% change of a measurement)\n  %-16s", "target");
  for (std::size_t i = 0; i < n; ++i) std::printf(" %14s", r.names[i].c_str());
  std::printf("\n");
  for (std::size_t row = 0; row < row_names.size(); ++row) {
    if (!problem.targets[row].history.empty()) continue;
    std::printf("  %-16s", row_names[row].c_str());
    for (std::size_t i = 0; i < n; ++i) std::printf(" %14.3f", r.elasticity[i * m + row_index[row]]);
    std::printf("\n");
  }
  if (out_dir) std::printf("  results written to %s/\n", out_dir->c_str());
  return 0;
}

}  // namespace underride::app::cmd_fit
