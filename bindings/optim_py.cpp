// Python bindings of underride::optim (design optimisation, Pareto fronts, parameter fitting).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>

#include "case_conversion.hpp"
#include "lumped_dispatch.hpp"
#include "underride/impact/impact_case.hpp"
#include "underride/optim/design_optimizer.hpp"
#include "underride/optim/fit.hpp"

namespace underride::py {
namespace {

/// The case and the model that runs it, chosen as `underride.impact()` chooses (lumped-car cases
/// through the lumped model, others through the rigid car, direct or oblique).
optim::ModelCase OptimCase(const pyb::object& case_obj, const pyb::object& overrides) {
  optim::ModelCase mc;
  if (IsLumpedPyCase(case_obj, overrides)) {
    lumped::LumpedCaseValues lv = ResolveLumpedPyCase(case_obj, overrides);
    mc.values = std::move(lv.values);  // refers to *lv.schema, which the evaluator now owns
    mc.model = std::make_unique<optim::LumpedImpactEvaluator>(std::move(lv.schema));
    return mc;
  }
  mc.model = std::make_unique<optim::RigidImpactEvaluator>();
  mc.values = ResolveCase(impact::ImpactSchema(), &impact::LoadCaseValues, case_obj, overrides);
  return mc;
}

std::vector<optim::DesignVariable> Variables(const pyb::object& vars) {
  if (vars.is_none()) return optim::DefaultDesignVariables();
  std::vector<optim::DesignVariable> out;
  for (const auto& item : vars) {
    const auto t = item.cast<pyb::tuple>();
    if (t.size() != 3)
      throw InputError(InputError::Detail{{"<python>", 0}, "variables", "each variable is (key, lower, upper)",
                                          std::string(pyb::str(item)), "a 3-tuple", ""});
    out.push_back({t[0].cast<std::string>(), t[1].cast<double>(), t[2].cast<double>(), ""});
  }
  return out;
}

pyb::dict PointDict(const std::vector<std::string>& names, const optim::DesignPoint& p) {
  pyb::dict d;
  pyb::dict design;
  for (std::size_t i = 0; i < names.size(); ++i) design[pyb::str(names[i])] = p.x[i];
  d["design"] = design;
  d["objective"] = p.objective;
  d["mu_d"] = p.mu_d;
  d["mu_a"] = p.mu_a;
  d["mu_e"] = p.mu_e;
  d["feasible"] = p.feasible;
  d["max_violation"] = p.max_violation;
  d["constraints"] = p.constraints;
  pyb::list sc;
  for (const auto& s : p.scenarios) {
    pyb::dict e;
    e["name"] = s.name;
    e["weight"] = s.weight;
    e["objective"] = s.objective;
    pyb::dict q;
    for (const auto& [k, v] : s.performance.quantities) q[pyb::str(k)] = v;
    e["summary"] = q;
    e["mu_d"] = s.performance.mu_d;
    e["mu_a"] = s.performance.mu_a;
    e["mu_e"] = s.performance.mu_e;
    sc.append(e);
  }
  d["scenarios"] = sc;
  return d;
}

pyb::dict ResultDict(const optim::DesignResult& r, const std::string& model) {
  pyb::dict d = PointDict(r.names, r.optimum);
  d["model"] = model;
  d["status"] = optim::ToString(r.solver.status);
  d["solver"] = r.solver.backend;
  d["backend_status"] = r.solver.backend_status;
  d["evaluations"] = r.solver.evaluations;
  d["iterations"] = r.solver.iterations;
  d["wall_time_s"] = r.solver.wall_time_s;
  d["start"] = PointDict(r.names, r.start);
  return d;
}

std::vector<optim::Scenario> Scenarios(const pyb::object& obj, const Schema& schema, optim::Aggregate& agg) {
  std::vector<optim::Scenario> out;
  if (obj.is_none()) return out;
  if (pyb::isinstance<pyb::str>(obj) || pyb::hasattr(obj, "__fspath__")) {
    auto set = optim::LoadScenarios(pyb::str(obj).cast<std::string>(), schema);
    agg = set.aggregate;
    return set.scenarios;
  }
  int k = 0;
  for (const auto& item : obj) {
    const auto d = item.cast<pyb::dict>();
    optim::Scenario s;
    s.name = "s" + std::to_string(k++);
    for (const auto& [key, val] : d) {
      const auto ks = key.cast<std::string>();
      if (ks == "name") {
        s.name = val.cast<std::string>();
      } else if (ks == "weight") {
        s.weight = val.cast<double>();
      } else {
        s.settings.emplace_back(ks, val.cast<double>());
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

void Bind_optim(pyb::module_& m) {
  m.def("optim_solver_names", [] { return optim::SolverNames(); },
        "Names of the optimisation backends (sorted).");

  m.def(
      "optimize_design",
      [](const pyb::object& case_obj, double q1, double q2, const std::string& solver,
         const pyb::object& weights, const pyb::object& variables, const pyb::object& scenarios,
         const std::string& aggregate, const pyb::object& overrides, const pyb::object& start,
         int max_iterations, int starts, int restarts, int pulse_samples) {
        const optim::ModelCase mc = OptimCase(case_obj, overrides);
        const CaseValues& base = mc.values;
        const optim::Evaluator& model = *mc.model;
        optim::DesignProblem p;
        p.variables = Variables(variables);
        p.limits = {q1, q2};
        p.weights = optim::DefaultWeights(q1, q2);
        if (!weights.is_none()) {
          const auto w = weights.cast<std::vector<double>>();
          if (w.size() != 3)
            throw InputError(InputError::Detail{{"<python>", 0}, "weights", "need three weights",
                                                std::to_string(w.size()), "(alpha1, alpha2, alpha3)", ""});
          p.weights = {w[0], w[1], w[2]};
        }
        if (aggregate != "expected" && aggregate != "worst_case")
          throw InputError(InputError::Detail{{"<python>", 0}, "aggregate", "unknown aggregate", aggregate,
                                              "'expected' or 'worst_case'", ""});
        p.aggregate = aggregate == "worst_case" ? optim::Aggregate::kWorstCase : optim::Aggregate::kExpected;
        p.scenarios = Scenarios(scenarios, model.schema(), p.aggregate);
        std::vector<double> x0;
        if (!start.is_none()) x0 = start.cast<std::vector<double>>();
        optim::SolverOptions o;
        o.max_iterations = max_iterations;
        o.starts = starts;
        o.restarts = restarts;
        p.pulse_samples = pulse_samples;
        optim::DesignResult r;
        {
          pyb::gil_scoped_release release;
          r = optim::OptimizeDesign(p, base, model, solver, o, x0);
        }
        return ResultDict(r, model.name());
      },
      pyb::arg("case"), pyb::arg("q1"), pyb::arg("q2"), pyb::arg("solver") = "ipopt",
      pyb::arg("weights") = pyb::none(), pyb::arg("variables") = pyb::none(),
      pyb::arg("scenarios") = pyb::none(), pyb::arg("aggregate") = "expected",
      pyb::arg("overrides") = pyb::none(), pyb::arg("start") = pyb::none(),
      pyb::arg("max_iterations") = 200, pyb::arg("starts") = 8, pyb::arg("restarts") = 2,
      pyb::arg("pulse_samples") = 120);

  m.def(
      "evaluate_design",
      [](const pyb::object& case_obj, const pyb::dict& design, double q1, double q2,
         const pyb::object& weights, const pyb::object& overrides) {
        const optim::ModelCase mc = OptimCase(case_obj, overrides);
        const CaseValues& base = mc.values;
        const optim::Evaluator& model = *mc.model;
        optim::DesignProblem p;
        for (const auto& [k, v] : design) {
          const double x = v.cast<double>();
          p.variables.push_back({k.cast<std::string>(), x - 1.0 - std::abs(x), x + 1.0 + std::abs(x), ""});
        }
        p.limits = {q1, q2};
        p.weights = optim::DefaultWeights(q1, q2);
        if (!weights.is_none()) {
          const auto w = weights.cast<std::vector<double>>();
          if (w.size() == 3) p.weights = {w[0], w[1], w[2]};
        }
        optim::DesignNlp nlp(p, base, model);
        std::vector<double> x;
        std::vector<std::string> names;
        for (const auto& [k, v] : design) {
          x.push_back(v.cast<double>());
          names.push_back(k.cast<std::string>());
        }
        optim::DesignPoint d;
        {
          pyb::gil_scoped_release release;
          d = nlp.EvaluateDesign(x);
        }
        return PointDict(names, d);
      },
      pyb::arg("case"), pyb::arg("design"), pyb::arg("q1") = 0.1, pyb::arg("q2") = 1.0,
      pyb::arg("weights") = pyb::none(), pyb::arg("overrides") = pyb::none(),
      "U, mu_d, mu_a, mu_e and the constraints of one design {key: value}.");

  m.def(
      "pareto_front",
      [](const pyb::object& case_obj, const std::vector<double>& eps, const std::string& solver,
         const pyb::object& variables, const pyb::object& overrides) {
        const optim::ModelCase mc = OptimCase(case_obj, overrides);
        const CaseValues& base = mc.values;
        const optim::Evaluator& model = *mc.model;
        const auto vars = Variables(variables);
        std::vector<optim::ParetoPoint> front;
        {
          pyb::gil_scoped_release release;
          front = optim::SweepPareto(vars, eps, base, model, solver);
        }
        pyb::list out;
        for (const auto& pt : front) {
          pyb::dict d = ResultDict(pt.result, model.name());
          d["epsilon"] = pt.epsilon;
          out.append(d);
        }
        return out;
      },
      pyb::arg("case"), pyb::arg("mu_d"), pyb::arg("solver") = "nlopt_slsqp",
      pyb::arg("variables") = pyb::none(), pyb::arg("overrides") = pyb::none());

  m.def(
      "fit_parameters",
      [](const pyb::object& case_obj, const std::string& target_file, const pyb::object& parameters,
         const pyb::object& overrides) {
        const optim::ModelCase mc = OptimCase(case_obj, overrides);
        const CaseValues& base = mc.values;
        const optim::Evaluator& model = *mc.model;
        optim::FitProblem p = optim::LoadFitProblem(target_file, model.schema());
        if (!parameters.is_none()) p.parameters = Variables(parameters);
        optim::FitResult r;
        {
          pyb::gil_scoped_release release;
          r = optim::FitParameters(p, base, model);
        }
        pyb::dict d;
        d["status"] = optim::ToString(r.status);
        pyb::dict params, se, start;
        for (std::size_t i = 0; i < r.names.size(); ++i) {
          params[pyb::str(r.names[i])] = r.values[i];
          se[pyb::str(r.names[i])] = r.std_error[i];
          start[pyb::str(r.names[i])] = r.start[i];
        }
        d["parameters"] = params;
        d["std_error"] = se;
        d["start"] = start;
        pyb::dict res, model_vals, measured;
        for (std::size_t j = 0; j < r.residual_names.size(); ++j) {
          res[pyb::str(r.residual_names[j])] = r.residuals[j];
          model_vals[pyb::str(r.residual_names[j])] = r.model[j];
          measured[pyb::str(r.residual_names[j])] = r.measured[j];
        }
        d["residuals"] = res;
        d["model"] = model_vals;
        d["model_name"] = model.name();
        d["measured"] = measured;
        d["cost"] = r.cost;
        d["start_cost"] = r.start_cost;
        d["sensitivity"] = r.sensitivity;
        d["elasticity"] = r.elasticity;
        d["jacobian"] = r.jacobian;
        d["evaluations"] = r.evaluations;
        d["iterations"] = r.iterations;
        d["wall_time_s"] = r.wall_time_s;
        return d;
      },
      pyb::arg("case"), pyb::arg("targets"), pyb::arg("parameters") = pyb::none(),
      pyb::arg("overrides") = pyb::none());
}

}  // namespace underride::py
