#pragma once
// Shared by the lumped validation tests: the thesis's published LP numbers
// (data/references/thesis-lumped/lp_results.toml) and a run of a preset.
#include <catch2/catch.hpp>

#include <map>
#include <string>
#include <vector>

#include "underride/common/toml.hpp"
#include "underride/lumped/lumped_impact.hpp"

namespace underride::lumped::testing {

inline const std::map<std::string, toml::Value>& Reference() {
  static const std::map<std::string, toml::Value> out = [] {
    std::map<std::string, toml::Value> m;
    const auto doc = toml::ParseFile(std::string(UNDERRIDE_TEST_DATA_DIR) + "/references/thesis-lumped/lp_results.toml");
    for (auto& leaf : toml::Flatten(doc)) m[leaf.key] = leaf.value;
    return m;
  }();
  return out;
}
inline double Ref(const std::string& key) { return Reference().at(key).as_number(); }
inline double RefAt(const std::string& key, std::size_t i) { return Reference().at(key).array().at(i).as_number(); }

inline LumpedResult RunFull(const std::string& preset, const std::vector<std::string>& sets = {}) {
  const auto lv = LoadLumpedCaseValues(preset, sets);
  return SimulateLumpedImpact(BuildLumpedCase(lv.values));
}
inline LumpedSummary Run(const std::string& preset, const std::vector<std::string>& sets = {}) {
  return RunFull(preset, sets).summary;
}

inline double Frac(const LumpedSummary& s, const std::string& spring) {
  for (const auto& [k, v] : s.plastic_energy_frac)
    if (k == spring) return v;
  FAIL("no spring " << spring);
  return 0.0;
}

}  // namespace underride::lumped::testing
