#pragma once
// Shared output helpers of the optimisation commands (optimize, pareto, fit).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "underride/common/json.hpp"
#include "underride/optim/design_optimizer.hpp"

namespace underride::app {

/// Progress on stderr, at most every 0.5 s: "  iter 12  f = 2.345  violation = 0".
inline optim::ProgressFn MakeProgress(const std::string& label, bool enabled) {
  if (!enabled) return {};
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [label, last](int it, double f, double viol) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - *last).count() < 0.5) return;
    *last = now;
    std::fprintf(stderr, "  %s: iteration %d, objective %.6g, violation %.3g\n", label.c_str(), it, f, viol);
  };
}

/// {"objective", "mu_d", "mu_a", "mu_e", "design": {...}, "scenarios": [...]} fields of a point.
inline void WritePointFields(JsonWriter& w, const std::vector<std::string>& names, const optim::DesignPoint& p) {
  w.Key("design").BeginObject();
  for (std::size_t i = 0; i < names.size(); ++i) w.Field(names[i], p.x[i]);
  w.EndObject();
  w.Field("objective", p.objective);
  w.Field("mu_d", p.mu_d);
  w.Field("mu_a", p.mu_a);
  w.Field("mu_e", p.mu_e);
  w.Field("feasible", p.feasible);
  w.Field("max_violation", p.max_violation);
  w.Key("scenarios").BeginArray();
  for (const auto& s : p.scenarios) {
    w.BeginObject().Field("name", s.name).Field("weight", s.weight).Field("objective", s.objective);
    w.Field("mu_d", s.performance.mu_d).Field("mu_a", s.performance.mu_a).Field("mu_e", s.performance.mu_e);
    for (const auto& [k, v] : s.performance.quantities)
      if (k == "intrusion_max_m" || k == "accel_peak_ms2" || k == "separation_time_s" ||
          k == "rebound_velocity_ms" || k == "num_reimpacts" || k == "reached_limit" || k == "impact_loss_j" ||
          k == "damper_energy_j" || k == "energy_dissipated_frac" || k == "body_accel_peak_ms2" ||
          k == "bumper_force_peak_n" || k == "event_duration_s" || k == "body_displacement_max_m" ||
          k == "plastic_energy_total_frac" || k == "yaw_max_deg" || k == "friction_energy_frac")
        w.Field(k, v);
    w.EndObject();
  }
  w.EndArray();
}

}  // namespace underride::app
