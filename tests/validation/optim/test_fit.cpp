// Parameter identification: recovery of known parameters from synthetic measurements (closed
// form: a consistent data set is fitted exactly), the Gauss-Newton sensitivity against a re-fit,
// and the HIL spring identified from thesis §3.2.4 (the shipped preset).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "underride/impact/impact_case.hpp"
#include "underride/optim/fit.hpp"

using namespace underride;
using namespace underride::optim;

namespace {

FitTarget Scalar(const std::string& name, const std::string& quantity, double value, double sigma,
                 std::vector<std::pair<std::string, double>> settings) {
  FitTarget t;
  t.name = name;
  t.quantity = quantity;
  t.value = value;
  t.sigma = sigma;
  t.settings = std::move(settings);
  return t;
}

FitProblem SyntheticProblem(const CaseValues& truth, const Evaluator& model) {
  FitProblem p;
  p.parameters = {{"spring.k11", 2e4, 2e6, ""}, {"spring.k12", 0.0, 1e9, ""}};
  const std::vector<std::pair<std::string, double>> q = {
      {"intrusion_max_m", 0.01}, {"first_separation_time_s", 0.01}, {"accel_peak_ms2", 2.0}};
  for (double v : {1.0, 2.0}) {
    CaseValues c = truth;
    c.SetNumber("impact.speed", v);
    const Performance perf = model.Evaluate(c);
    for (const auto& [name, sigma] : q)
      p.targets.push_back(Scalar(name + "_" + std::to_string(static_cast<int>(v)), name, perf.Quantity(name),
                                 sigma, {{"impact.speed", v}}));
  }
  return p;
}

}  // namespace

TEST_CASE("fit recovers known spring parameters from consistent synthetic data", "[optim][validation]") {
  const RigidImpactEvaluator model;
  CaseValues truth = impact::LoadCaseValues("thesis-hil-damper");
  truth.SetNumber("spring.k11", 3.0e5);
  truth.SetNumber("spring.k12", 5.0e7);
  const FitProblem p = SyntheticProblem(truth, model);
  const CaseValues start = impact::LoadCaseValues("thesis-hil-damper");  // k11 = 1.6e5, k12 = 0
  const FitResult r = FitParameters(p, start, model);
  INFO("k11 " << r.values[0] << ", k12 " << r.values[1] << ", cost " << r.cost);
  CHECK(r.status == FitStatus::kConverged);
  // Exact data: the minimum is the truth; 1e-4 relative is the integrator (rtol 1e-9) and
  // finite-difference resolution of a cost that is flat to O(δ²) near it.
  CHECK(r.values[0] == Approx(3.0e5).epsilon(1e-4));
  CHECK(r.values[1] == Approx(5.0e7).epsilon(1e-3));
  CHECK(r.cost < 1e-8);
  CHECK(r.start_cost > 1.0);
  for (double res : r.residuals) CHECK(std::abs(res) < 1e-4);

  // Sensitivity dp/dy against a re-fit with one measurement moved by δ (linear regime).
  FitProblem moved = p;
  const std::size_t j = 2;  // accel at 1 m/s
  const double delta = 0.05 * p.targets[j].sigma;
  moved.targets[j].value += delta;
  const FitResult r2 = FitParameters(moved, start, model, {}, r.values);
  const std::size_t m = p.targets.size();
  for (std::size_t i = 0; i < 2; ++i) {
    const double predicted = r.sensitivity[i * m + j] * delta;
    const double actual = r2.values[i] - r.values[i];
    INFO("parameter " << i << ": predicted " << predicted << ", re-fit " << actual);
    // 5 %: the re-fit is converged to ~1e-4 relative in p, the response is linear to O(δ).
    CHECK(actual == Approx(predicted).epsilon(0.05).margin(1e-6 * std::abs(r.values[i])));
  }
}

TEST_CASE("HIL guard spring identified from thesis 3.2.4 (preset thesis-hil-identified)", "[optim][validation]") {
  const RigidImpactEvaluator model;
  const std::string dir = UNDERRIDE_TEST_DATA_DIR;
  const FitProblem p = LoadFitProblem(dir + "/references/thesis-hil/targets.toml", model.schema());
  REQUIRE(p.targets.size() == 8);
  REQUIRE(p.parameters.size() == 2);
  const FitResult r = FitParameters(p, impact::LoadCaseValues("thesis-hil-damper"), model);
  CHECK(r.status == FitStatus::kConverged);
  const CaseValues preset = impact::LoadCaseValues("thesis-hil-identified");
  // The preset records the fit to 4 digits.
  CHECK(r.values[0] == Approx(preset.Number("spring.k11")).epsilon(1e-3));
  CHECK(r.values[1] == Approx(preset.Number("spring.k12")).epsilon(1e-3));
  // Every residual within 2 sigma of the text's numbers, and far below the assumed spring's.
  for (double res : r.residuals) CHECK(std::abs(res) < 2.0);
  CHECK(r.cost < 0.05 * r.start_cost);
  for (double se : r.std_error) CHECK(se > 0.0);
}

TEST_CASE("target files: errors cite file:line and the nearest key", "[optim]") {
  const auto path = std::filesystem::temp_directory_path() / "underride_bad_targets.toml";
  std::ofstream(path) << "[fit]\nparameters = [\"spring.k11\"]\nlower = [1e4]\nupper = [1e6]\n"
                         "[targets.a]\nquantity = \"intrusion_max_m\"\nvalue = 0.1\nimpact.sped = 1.0\n";
  CHECK_THROWS_WITH(LoadFitProblem(path.string(), impact::ImpactSchema()),
                    Catch::Contains("underride_bad_targets.toml:8") && Catch::Contains("impact.speed"));
  std::ofstream(path) << "[fit]\nparameters = [\"spring.k11\"]\nlower = [1e4]\n"
                         "[targets.a]\nquantity = \"intrusion_max_m\"\nvalue = 0.1\n";
  CHECK_THROWS_WITH(LoadFitProblem(path.string(), impact::ImpactSchema()),
                    Catch::Contains("bounds do not match"));
  const RigidImpactEvaluator model;
  FitProblem p;
  p.parameters = {{"spring.k11", 1e4, 1e6, ""}};
  p.targets = {Scalar("a", "intrusion_max", 0.1, 0.01, {})};
  CHECK_THROWS_WITH(FitParameters(p, impact::LoadCaseValues("thesis-hil-damper"), model),
                    Catch::Contains("unknown model quantity") && Catch::Contains("intrusion_max_m"));
}

TEST_CASE("fit to a whole time history (car displacement) recovers the spring", "[optim][validation]") {
  // Synthetic "measurement": x(t) of the 1 m/s HIL impact with k11 = 3e5 N/m, k12 = 5e7 N/m^3 at
  // 41 times over the coupled phase, written as CSV next to a target file.
  const RigidImpactEvaluator model;
  CaseValues truth = impact::LoadCaseValues("thesis-hil-damper");
  truth.SetNumber("spring.k11", 3.0e5);
  truth.SetNumber("spring.k12", 5.0e7);
  std::vector<double> times;
  for (int k = 0; k <= 40; ++k) times.push_back(0.005 * k);
  const std::vector<double> x = model.EvaluateHistory(truth, "x", times);
  const auto dir = std::filesystem::temp_directory_path() / "underride_fit_history";
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "x_1ms.csv");
    csv.precision(17);
    csv << "t,x\n";
    for (std::size_t k = 0; k < times.size(); ++k) csv << times[k] << "," << x[k] << "\n";
  }
  std::ofstream(dir / "targets.toml") << "[fit]\nparameters = [\"spring.k11\", \"spring.k12\"]\n"
                                         "lower = [2e4, 0.0]\nupper = [2e6, 1e9]\n"
                                         "[targets.x1]\nhistory = \"x\"\nfile = \"x_1ms.csv\"\nsigma = 0.001\n"
                                         "impact.speed = 1.0\n";
  const FitProblem p = LoadFitProblem((dir / "targets.toml").string(), model.schema());
  REQUIRE(p.targets.size() == 1);
  REQUIRE(p.targets[0].series.size() == 41);
  const FitResult r = FitParameters(p, impact::LoadCaseValues("thesis-hil-damper"), model);
  INFO("k11 " << r.values[0] << ", k12 " << r.values[1] << ", cost " << r.cost);
  REQUIRE(r.residual_names.size() == 41);
  CHECK(r.residual_names[3] == "x1[3]");
  CHECK(r.status == FitStatus::kConverged);
  // Exact data sampled from the same model (history interpolation is exact at the 1e-4 s output
  // grid these times lie on): recovered to the integrator / difference resolution.
  CHECK(r.values[0] == Approx(3.0e5).epsilon(1e-3));
  CHECK(r.values[1] == Approx(5.0e7).epsilon(1e-2));
  CHECK(r.cost < 1e-6);
  CHECK_THROWS_WITH(model.EvaluateHistory(truth, "xx", times), Catch::Contains("unknown history column") &&
                                                                  Catch::Contains("contact_force"));
}
