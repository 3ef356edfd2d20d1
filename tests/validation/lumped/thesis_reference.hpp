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

/// The trends of Table 4.6 across the Opt designs: every damped guard lowers the body peak below
/// `peak_ratio` × the barrier's and the springs' plastic work below the barrier's; the peak falls,
/// the intrusion grows and the total absorbed energy falls from Opt 1 to Opt 3.
inline void CheckOptTrends(const LumpedSummary& barrier, const LumpedSummary& o1, const LumpedSummary& o2,
                           const LumpedSummary& o3, double peak_ratio) {
  for (const auto* o : {&o1, &o2, &o3}) {
    CHECK(o->body_accel_peak_ms2 < peak_ratio * barrier.body_accel_peak_ms2);
    CHECK(o->plastic_energy_total_frac < barrier.plastic_energy_total_frac);
    CHECK(o->energy_balance_error < 1e-6);
  }
  CHECK(o1.body_accel_peak_ms2 > o2.body_accel_peak_ms2);
  CHECK(o2.body_accel_peak_ms2 > o3.body_accel_peak_ms2);
  CHECK(o1.intrusion_max_m < o2.intrusion_max_m);
  CHECK(o2.intrusion_max_m < o3.intrusion_max_m);
  CHECK(o1.total_energy_frac > o2.total_energy_frac);
  CHECK(o2.total_energy_frac > o3.total_energy_frac);
}

}  // namespace underride::lumped::testing
