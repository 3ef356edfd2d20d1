#include "underride/optim/design_problem.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "underride/common/error.hpp"
#include "underride/common/toml.hpp"

namespace underride::optim {
namespace {

InputError Problem(const std::string& where, const std::string& key, const std::string& problem,
                   const std::string& given, const std::string& expected, const std::string& hint = "") {
  return InputError(InputError::Detail{{where, 0}, key, problem, given, expected, hint});
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void CheckNumericKey(const Schema& schema, const std::string& key, const std::string& where) {
  const KeyDef* def = schema.Find(key);
  if (def == nullptr)
    throw Problem(where, key, "unknown case key", "'" + key + "'", "a numeric case key",
                  "did you mean '" + schema.Nearest(key) + "'?");
  if (def->type != KeyType::kNumber)
    throw Problem(where, key, "not a numeric key", "'" + key + "'", "a numeric case key",
                  "only numbers can be design variables, fit parameters or scenario settings");
}

}  // namespace

std::vector<DesignVariable> DefaultDesignVariables() {
  return {{"damper.damping_ratio", 0.1, 2.0, "xi_c"},
          {"damper.compression_slope", 0.0, 1.0, "n_c"},
          {"damper.compression_knee", 0.0, 6.0, "v_c"},
          {"damper.rebound_ratio", 0.2, 3.0, "p"},
          {"damper.rebound_slope", 0.1, 1.0, "n_e"},
          {"damper.rebound_knee", -2.0, 0.0, "v_e"},
          {"spring.k11", 5.0e4, 1.0e7, "k11"},
          {"spring.k12", 0.0, 5.0e7, "k12"},
          {"stop.stiffness", 0.0, 1.0e7, "k_st"}};
}

ThesisConstraintSet GetThesisConstraintSet(int index) {
  ThesisConstraintSet s;
  switch (index) {
    case 1:
      s.limits = {0.1, 1.0};
      s.weights = {10.0, 1.0, 1.2};
      s.printed_design = {{"damper.damping_ratio", 0.500}, {"damper.compression_slope", 0.679},
                          {"damper.compression_knee", 2.000}, {"damper.rebound_ratio", 1.111},
                          {"damper.rebound_slope", 1.0},       {"spring.k11", 2.424e6},
                          {"spring.k12", 3.083e6},             {"stop.stiffness", 4.032e6}};
      s.printed_intrusion_m = 0.300;
      s.printed_accel_ms2 = 312.8;
      s.printed_energy_pct = 81.6;
      break;
    case 2:
      s.limits = {0.15, 0.75};
      s.weights = {6.67, 1.33, 1.2};
      s.printed_design = {{"damper.damping_ratio", 0.353}, {"damper.compression_slope", 0.911},
                          {"damper.compression_knee", 2.293}, {"damper.rebound_ratio", 1.500},
                          {"damper.rebound_slope", 1.0},       {"spring.k11", 1.407e6},
                          {"spring.k12", 1.650e6},             {"stop.stiffness", 1.423e6}};
      s.printed_intrusion_m = 0.398;
      s.printed_accel_ms2 = 235.4;
      s.printed_energy_pct = 76.4;
      break;
    case 3:
      s.limits = {0.2, 0.5};
      s.weights = {5.0, 2.0, 1.2};
      s.printed_design = {{"damper.damping_ratio", 0.370}, {"damper.compression_slope", 0.884},
                          {"damper.compression_knee", 2.000}, {"damper.rebound_ratio", 1.043},
                          {"damper.rebound_slope", 1.0},       {"spring.k11", 0.572e6},
                          {"spring.k12", 0.926e6},             {"stop.stiffness", 0.934e6}};
      s.printed_intrusion_m = 0.600;
      s.printed_accel_ms2 = 156.2;
      s.printed_energy_pct = 71.3;
      break;
    default:
      throw Problem("thesis constraint set", "index", "no such thesis constraint set",
                    std::to_string(index), "1, 2 or 3 (Table 3.3's columns)");
  }
  return s;
}

int FindThesisConstraintSet(double q1, double q2) {
  for (int i = 1; i <= 3; ++i) {
    const auto s = GetThesisConstraintSet(i);
    if (std::abs(s.limits.intrusion - q1) < 1e-9 && std::abs(s.limits.acceleration - q2) < 1e-9) return i;
  }
  return 0;
}

ObjectiveWeights DefaultWeights(double q1, double q2) {
  const int i = FindThesisConstraintSet(q1, q2);
  if (i > 0) return GetThesisConstraintSet(i).weights;
  ObjectiveWeights w;
  w.intrusion = std::isfinite(q1) ? 1.0 / q1 : 0.0;
  w.acceleration = std::isfinite(q2) ? 1.0 / q2 : 0.0;
  w.energy = 1.2;
  return w;
}

void ValidateDesignProblem(const DesignProblem& p, const Schema& schema) {
  const std::string where = "design problem";
  if (p.variables.empty())
    throw Problem(where, "variables", "no design variables", "none", "at least one numeric case key");
  std::set<std::string> seen;
  for (const auto& v : p.variables) {
    CheckNumericKey(schema, v.key, where);
    if (!seen.insert(v.key).second)
      throw Problem(where, v.key, "design variable given twice", v.key, "each key once");
    if (!std::isfinite(v.lower) || !std::isfinite(v.upper) || !(v.lower < v.upper))
      throw Problem(where, v.key, "invalid bounds", "[" + Num(v.lower) + ", " + Num(v.upper) + "]",
                    "finite lower < upper");
  }
  const auto& w = p.weights;
  for (const auto& [name, val] : {std::pair<const char*, double>{"alpha1", w.intrusion},
                                  {"alpha2", w.acceleration}, {"alpha3", w.energy}})
    if (!std::isfinite(val) || val < 0.0)
      throw Problem(where, name, "invalid objective weight", Num(val), "a finite value >= 0");
  for (const auto& [name, val] : {std::pair<const char*, double>{"q1", p.limits.intrusion},
                                  {"q2", p.limits.acceleration}})
    if (!(val > 0.0))
      throw Problem(where, name, "invalid constraint limit", Num(val), "a value > 0 (inf: no constraint)");
  if (!(p.margin >= 0.0 && p.margin < 0.1))
    throw Problem(where, "margin", "invalid constraint margin", Num(p.margin), "0 <= margin < 0.1");
  if (p.pulse_samples < 0 || p.pulse_samples > 10000)
    throw Problem(where, "pulse_samples", "invalid number of pulse samples", std::to_string(p.pulse_samples),
                  "0 (maximum only) to 10000");
  seen.clear();
  for (const auto& s : p.scenarios) {
    if (!seen.insert(s.name).second)
      throw Problem(where, "scenarios." + s.name, "scenario name given twice", s.name, "unique names");
    if (!(s.weight > 0.0) || !std::isfinite(s.weight))
      throw Problem(where, "scenarios." + s.name + ".weight", "invalid scenario weight", Num(s.weight),
                    "a finite value > 0");
    for (const auto& [k, v] : s.settings) {
      CheckNumericKey(schema, k, where + ", scenario " + s.name);
      if (!std::isfinite(v))
        throw Problem(where, "scenarios." + s.name + "." + k, "not a finite number", Num(v), "a number");
    }
  }
}

namespace {

/// Reads the leaves of one named sub-table: `special` keys into a map, the rest as settings.
void ReadSettings(const toml::Value& table, const std::string& prefix, const Schema& schema,
                  const std::set<std::string>& special,
                  std::vector<std::pair<std::string, toml::Value>>& special_out,
                  std::vector<std::pair<std::string, double>>& settings) {
  for (const auto& leaf : toml::Flatten(table)) {
    if (special.count(leaf.key)) {
      special_out.emplace_back(leaf.key, leaf.value);
      continue;
    }
    const KeyDef* def = schema.Find(leaf.key);
    if (def == nullptr || def->type != KeyType::kNumber) {
      std::string hint;
      std::string nearest = schema.Nearest(leaf.key);
      for (const auto& s : special)
        if (EditDistance(s, leaf.key) < EditDistance(nearest, leaf.key)) nearest = s;
      throw InputError(InputError::Detail{leaf.value.where, prefix + "." + leaf.key,
                                          def == nullptr ? "unknown key" : "not a numeric case key",
                                          "'" + leaf.key + "'", "a numeric case key or one of the entry's own keys",
                                          "did you mean '" + nearest + "'?"});
    }
    if (!leaf.value.is_number())
      throw InputError(InputError::Detail{leaf.value.where, prefix + "." + leaf.key, "not a number",
                                          leaf.value.ToToml(), "a number", ""});
    settings.emplace_back(leaf.key, leaf.value.as_number());
  }
}

}  // namespace

ScenarioSet LoadScenarios(const std::string& path, const Schema& schema) {
  const toml::Value doc = toml::ParseFile(path);
  ScenarioSet out;
  bool have_table = false;
  for (const auto& [key, val] : doc.table()) {
    if (key == "aggregate") {
      const std::string a = val.is_string() ? std::get<std::string>(val.data) : "";
      if (a == "expected") {
        out.aggregate = Aggregate::kExpected;
      } else if (a == "worst_case") {
        out.aggregate = Aggregate::kWorstCase;
      } else {
        throw InputError(InputError::Detail{val.where, "aggregate", "unknown aggregate", val.ToToml(),
                                            "\"expected\" or \"worst_case\"", ""});
      }
    } else if (key == "scenarios" && val.is_table()) {
      have_table = true;
      for (const auto& [name, sc] : val.table()) {
        if (!sc.is_table())
          throw InputError(InputError::Detail{sc.where, "scenarios." + name, "not a table", sc.ToToml(),
                                              "[scenarios." + name + "] with case keys", ""});
        Scenario s;
        s.name = name;
        std::vector<std::pair<std::string, toml::Value>> special;
        ReadSettings(sc, "scenarios." + name, schema, {"weight"}, special, s.settings);
        for (const auto& [k, v] : special) {
          if (!v.is_number() || !(v.as_number() > 0.0))
            throw InputError(InputError::Detail{v.where, "scenarios." + name + ".weight",
                                                "invalid scenario weight", v.ToToml(), "a number > 0", ""});
          s.weight = v.as_number();
        }
        out.scenarios.push_back(std::move(s));
      }
    } else {
      throw InputError(InputError::Detail{val.where, key, "unknown entry in a scenario file", "'" + key + "'",
                                          "'aggregate' or [scenarios.NAME] tables", ""});
    }
  }
  if (!have_table || out.scenarios.empty())
    throw InputError(InputError::Detail{{path, 0}, "scenarios", "no scenarios", "",
                                        "one or more [scenarios.NAME] tables",
                                        "e.g. [scenarios.s30] with impact.speed_kmh = 30"});
  return out;
}

DesignVariable ParseVariableSpec(const std::string& spec, const std::string& origin) {
  const auto eq = spec.find('=');
  const auto colon = spec.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos || eq == 0)
    throw InputError(InputError::Detail{{origin, 0}, "", "malformed variable", "'" + spec + "'",
                                        "key=lower:upper", "e.g. spring.k11=1e5:5e6"});
  DesignVariable v;
  v.key = spec.substr(0, eq);
  const auto num = [&](const std::string& s) {
    try {
      std::size_t pos = 0;
      const double x = std::stod(s, &pos);
      if (pos != s.size()) throw std::invalid_argument("trailing");
      return x;
    } catch (const std::exception&) {
      throw InputError(InputError::Detail{{origin, 0}, v.key, "bound is not a number", "'" + s + "'",
                                          "key=lower:upper", ""});
    }
  };
  v.lower = num(spec.substr(eq + 1, colon - eq - 1));
  v.upper = num(spec.substr(colon + 1));
  return v;
}

void SetCaseNumber(CaseValues& values, const std::string& key, double v, const std::string& origin) {
  if (key == "impact.speed_kmh" && values.Has("impact.speed")) {
    values.SetNumber("impact.speed", v / 3.6, origin);
  } else if (key == "impact.speed" && values.Has("impact.speed_kmh")) {
    values.SetNumber("impact.speed_kmh", v * 3.6, origin);
  } else {
    values.SetNumber(key, v, origin);
  }
}

}  // namespace underride::optim
