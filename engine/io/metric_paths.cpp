#include "engine/io/metric_paths.hpp"

namespace skelarm {

const std::vector<MetricPath>& known_metrics() {
  using K = MetricKind;
  // DESIGN.md "Metrics"; the report writes each of these under the same nested keys.
  static const std::vector<MetricPath> metrics = {
      {"joint_error.rms_norm", K::number},
      {"joint_error.max_norm", K::number},
      {"joint_error.mean_norm", K::number},
      {"joint_error.final_norm", K::number},
      {"endpoint_error.rms_norm", K::number},
      {"endpoint_error.max_norm", K::number},
      {"endpoint_error.mean_norm", K::number},
      {"endpoint_error.final_norm", K::number},
      {"endpoint.final_error", K::number},
      {"endpoint.reached", K::boolean},
      {"endpoint.first_time_within_tolerance", K::number},
      {"endpoint.settle_time", K::number},
      {"endpoint.overshoot", K::number},
      {"torque.peak_abs", K::number},
      {"torque.rms", K::number},
      {"torque.integral_squared", K::number},
      {"torque.saturation_fraction", K::number},
      {"limits.contacts", K::number},
      {"limits.time_at_limit", K::number},
      {"ik.not_converged", K::number},
      {"ik.max_residual", K::number},
      {"mpc.solve_time_mean", K::number},
      {"mpc.solve_time_p95", K::number},
      {"mpc.solve_time_max", K::number},
      {"mpc.fallbacks", K::number},
      {"run.diverged", K::boolean},
  };
  return metrics;
}

const MetricPath* find_metric(std::string_view name) {
  for (const MetricPath& m : known_metrics())
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace skelarm
