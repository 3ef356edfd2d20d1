// Every backend on the same closed-form NLPs (STYLE.md section 2: one loop, all solvers), the
// finite-difference gradient against the analytic one, the registry and Solve()'s validation.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "underride/common/error.hpp"
#include "underride/optim/solver_interface.hpp"

using namespace underride;
using namespace underride::optim;

namespace {

/// min (u0 − 0.7)² + (u1 − 0.2)²  s.t. 1 − u0 − u1 ≤ 0, u ∈ [0,1]²:
/// the projection onto u0 + u1 = 1 is u* = (0.75, 0.25), f* = 0.005.
class ProjectionNlp final : public FiniteDifferenceNlp {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void Bounds(double* lo, double* hi) const override { lo[0] = lo[1] = 0.0; hi[0] = hi[1] = 1.0; }
  void StartPoint(double* u) const override { u[0] = 0.1; u[1] = 0.1; }

 private:
  bool DoEvaluate(const double* u, double* f, double* g) override {
    *f = (u[0] - 0.7) * (u[0] - 0.7) + (u[1] - 0.2) * (u[1] - 0.2);
    g[0] = 1.0 - u[0] - u[1];
    return true;
  }
};

/// min −(u0 + 2 u1) s.t. u0² + u1² − 1 ≤ 0, u ∈ [−2, 2]²: u* = (1, 2)/√5, f* = −√5.
class CircleNlp final : public FiniteDifferenceNlp {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void Bounds(double* lo, double* hi) const override { lo[0] = lo[1] = -2.0; hi[0] = hi[1] = 2.0; }
  void StartPoint(double* u) const override { u[0] = -1.0; u[1] = 0.5; }

 private:
  bool DoEvaluate(const double* u, double* f, double* g) override {
    *f = -(u[0] + 2.0 * u[1]);
    g[0] = u[0] * u[0] + u[1] * u[1] - 1.0;
    return true;
  }
};

}  // namespace

TEST_CASE("every backend solves the same closed-form problems", "[optim][backend]") {
  for (const auto& name : SolverNames()) {
    const auto solver = MakeSolver(name);
    SolverOptions o;
    o.tolerance = 1e-8;
    o.starts = 4;
    // Tolerances: the gradient backends converge to ~1e-6 here; COBYLA's linear models stop
    // at ~1e-4 (ftol on a 1e-6 constraint tolerance); ISRES is a seeded stochastic search with a
    // 20000-evaluation budget, so it is only asked for 2 decimals.
    const double tol = name == "nlopt_isres" ? 2e-2 : name == "nlopt_cobyla" ? 5e-4 : 1e-4;
    {
      ProjectionNlp p;
      const SolverResult r = solver->Solve(p, o);
      INFO(name << ": " << r.backend_status);
      CHECK(r.backend == name);
      CHECK((r.status == SolverStatus::kSolved || r.status == SolverStatus::kAcceptable));
      CHECK(r.u[0] == Approx(0.75).margin(tol));
      CHECK(r.u[1] == Approx(0.25).margin(tol));
      CHECK(r.objective == Approx(0.005).margin(tol));
      CHECK(r.max_violation <= 1e-5);
      CHECK(r.evaluations > 0);
      CHECK(r.wall_time_s >= 0.0);
    }
    {
      CircleNlp p;
      const SolverResult r = solver->Solve(p, o);
      INFO(name << ": " << r.backend_status);
      CHECK((r.status == SolverStatus::kSolved || r.status == SolverStatus::kAcceptable));
      CHECK(r.u[0] == Approx(1.0 / std::sqrt(5.0)).margin(tol));
      CHECK(r.u[1] == Approx(2.0 / std::sqrt(5.0)).margin(tol));
      CHECK(r.objective == Approx(-std::sqrt(5.0)).margin(tol));
      CHECK(r.max_violation <= 1e-5);
    }
  }
}

TEST_CASE("finite-difference gradient matches the analytic gradient", "[optim][derivative]") {
  CircleNlp p;
  const double u[2] = {0.3, -0.4};
  double gf[2], jac[2];
  REQUIRE(p.Gradient(u, gf, jac));
  // f = −(u0 + 2u1) and g = u0² + u1² − 1: central differences are exact for quadratics up to
  // round-off (h = 1e-4 of the range 4).
  CHECK(gf[0] == Approx(-1.0).margin(1e-9));
  CHECK(gf[1] == Approx(-2.0).margin(1e-9));
  CHECK(jac[0] == Approx(0.6).margin(1e-9));
  CHECK(jac[1] == Approx(-0.8).margin(1e-9));
  CHECK(p.evaluations() == 5);  // centre + 2 per variable
  // At the bound the difference is one-sided and stays inside the box.
  const double ub[2] = {2.0, -2.0};
  REQUIRE(p.Gradient(ub, gf, jac));
  CHECK(jac[0] == Approx(4.0).margin(1e-3));   // O(h) one-sided error: h = 4e-4
  CHECK(jac[1] == Approx(-4.0).margin(1e-3));
  // A repeated call at the same point is served from the cache.
  const long before = p.evaluations();
  REQUIRE(p.Gradient(ub, gf, jac));
  CHECK(p.evaluations() == before);
}

TEST_CASE("solver registry is sorted and rejects unknown names helpfully", "[optim]") {
  const auto names = SolverNames();
  CHECK(std::is_sorted(names.begin(), names.end()));
  CHECK(names.front() == std::string(DefaultSolverName()));
  for (const auto& n : names) {
    CHECK(MakeSolver(n)->name() == n);
    CHECK_FALSE(SolverDescription(n).empty());
  }
  CHECK_THROWS_WITH(MakeSolver("nlopt_slsq"), Catch::Contains("unknown optimisation solver") &&
                                                  Catch::Contains("did you mean 'nlopt_slsqp'") &&
                                                  Catch::Contains("ipopt, nlopt_cobyla"));
  CHECK(MakeSolver("nlopt_cobyla")->uses_gradients() == false);
  CHECK(MakeSolver("ipopt")->uses_gradients() == true);
}

TEST_CASE("Solve validates options before running", "[optim]") {
  ProjectionNlp p;
  SolverOptions o;
  o.max_iterations = 0;
  CHECK_THROWS_WITH(MakeSolver("ipopt")->Solve(p, o), Catch::Contains("max_iterations"));
  o = {};
  o.tolerance = -1.0;
  CHECK_THROWS_WITH(MakeSolver("nlopt_slsqp")->Solve(p, o), Catch::Contains("tolerance"));
  o = {};
  o.starts = 0;
  CHECK_THROWS_WITH(MakeSolver("nlopt_multistart")->Solve(p, o), Catch::Contains("starts"));
}

TEST_CASE("an infeasible problem is reported as infeasible", "[optim][backend]") {
  // g = 3 − u0 − u1 ≤ 0 cannot hold in the unit box.
  class Infeasible final : public FiniteDifferenceNlp {
   public:
    int num_variables() const override { return 2; }
    int num_constraints() const override { return 1; }
    void Bounds(double* lo, double* hi) const override { lo[0] = lo[1] = 0.0; hi[0] = hi[1] = 1.0; }
    void StartPoint(double* u) const override { u[0] = u[1] = 0.5; }

   private:
    bool DoEvaluate(const double* u, double* f, double* g) override {
      *f = u[0] * u[0] + u[1] * u[1];
      g[0] = 3.0 - u[0] - u[1];
      return true;
    }
  };
  for (const char* name : {"ipopt", "nlopt_slsqp", "nlopt_cobyla"}) {
    Infeasible p;
    const SolverResult r = MakeSolver(name)->Solve(p, {});
    INFO(name << ": " << r.backend_status);
    CHECK(r.status != SolverStatus::kSolved);
    CHECK(r.status != SolverStatus::kAcceptable);
    CHECK(r.max_violation >= 1.0 - 1e-6);
  }
}

TEST_CASE("phase I: the feasibility NLP walks an infeasible start into the feasible set", "[optim][backend]") {
  // ProjectionNlp from (0.1, 0.1): g = 0.8. Phase I, min tau s.t. g(u) <= tau, has its optimum at
  // the corner u = (1, 1), tau = -1 (tau's lower bound); CircleNlp from (-1, 0.5): g = 0.25, and
  // the phase-I optimum is the centre, tau = -1.
  for (const char* name : {"ipopt", "nlopt_slsqp", "nlopt_cobyla"}) {
    const auto solver = MakeSolver(name);
    SolverOptions o;
    o.tolerance = 1e-8;
    const double tol = std::string(name) == "nlopt_cobyla" ? 5e-4 : 1e-5;
    {
      ProjectionNlp p;
      FeasibilityNlp f(p);
      CHECK(f.num_variables() == 3);
      CHECK(f.start_violation() == Approx(0.8).epsilon(1e-12));
      const SolverResult r = solver->Solve(f, o);
      INFO(name << ": " << r.backend_status);
      CHECK(r.objective == Approx(-1.0).margin(tol));
      CHECK(r.u[0] + r.u[1] == Approx(2.0).margin(tol));
      // Gradient: d tau = 1; each constraint g - tau has the column -1 for tau.
      std::vector<double> gf(3), jac(3);
      REQUIRE(f.Gradient(r.u.data(), gf.data(), jac.data()));
      CHECK(gf[0] == 0.0);
      CHECK(gf[2] == 1.0);
      CHECK(jac[0] == Approx(-1.0).margin(1e-9));
      CHECK(jac[1] == Approx(-1.0).margin(1e-9));
      CHECK(jac[2] == -1.0);
    }
    {
      // Stopped as soon as a feasible point has tau <= -0.1: feasible for the original problem.
      CircleNlp p;
      FeasibilityNlp f(p);
      SolverOptions os = o;
      os.stop_objective = -0.1;
      const SolverResult r = solver->Solve(f, os);
      INFO(name << ": " << r.backend_status);
      CHECK(r.status == SolverStatus::kSolved);
      CHECK(r.objective <= -0.1);
      CHECK(r.u[0] * r.u[0] + r.u[1] * r.u[1] - 1.0 <= -0.1 + 1e-6);
      // The backend says why it stopped (a linear objective may jump to tau = -1 in one step,
      // so the point itself cannot tell).
      const bool said = r.backend_status.find("STOP_OBJECTIVE_REACHED") != std::string::npos ||
                        r.backend_status.find("objective target reached") != std::string::npos;
      CHECK(said);
    }
  }
}

TEST_CASE("PushInside moves a start into the box as Ipopt's bound_push/bound_frac do", "[optim][unit]") {
  const auto u = PushInside({0.0, 1.0, 0.5, -9.5}, {0.0, 0.0, 0.0, -10.0}, {1.0, 1.0, 1.0, 10.0}, 0.2);
  CHECK(u[0] == 0.2);                           // min(0.2 max(1, 0), 0.2 * 1)
  CHECK(u[1] == 0.8);
  CHECK(u[2] == 0.5);                           // already inside
  CHECK(u[3] == Approx(-8.0).epsilon(1e-14));   // min(0.2 * 10, 0.2 * 20) from -10
}
