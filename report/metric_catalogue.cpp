#include "report/metric_catalogue.hpp"

#include <stdexcept>

#include "engine/base/text.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/suggest.hpp"

namespace skelarm::report {

namespace {

std::optional<MetricValue> number(const std::optional<double>& v) {
  if (!v) return std::nullopt;
  return MetricValue{*v};
}
std::optional<MetricValue> number(const std::optional<int>& v) {
  if (!v) return std::nullopt;
  return MetricValue{static_cast<double>(*v)};
}
std::optional<MetricValue> flag(const std::optional<bool>& v) {
  if (!v) return std::nullopt;
  return MetricValue{*v};
}

/// A statistic of an error block; nullopt when the block is unavailable.
template <double ErrorStatistics::*member>
std::optional<MetricValue> error_stat(const TrackingError& e) {
  if (!e.stats) return std::nullopt;
  return MetricValue{(*e.stats).*member};
}
template <double ErrorStatistics::*member>
std::optional<MetricValue> joint_stat(const Metrics& m) {
  return error_stat<member>(m.joint_error);
}
template <double ErrorStatistics::*member>
std::optional<MetricValue> endpoint_stat(const Metrics& m) {
  return error_stat<member>(m.endpoint_error);
}

/// An MPC solve-time statistic; nullopt when the run had no MPC solver.
template <std::optional<double> MpcMetrics::*member>
std::optional<MetricValue> mpc_stat(const Metrics& m) {
  return m.mpc ? number((*m.mpc).*member) : std::nullopt;
}

using ES = ErrorStatistics;
using K = MetricKind;
using D = MetricDirection;

}  // namespace

// A table, not logic: one entry per metric, so it is as long as the catalogue.
const std::vector<MetricInfo>& metric_catalogue() {
  // DESIGN.md "Metrics"; metrics.json writes each of these under the same nested keys.
  static const std::vector<MetricInfo> catalogue = {
      {.path = "joint_error.rms_norm",
       .unit = "rad",
       .kind = K::number,
       .value = joint_stat<&ES::rms_norm>,
       .description = "RMS over frames of the joint error norm |q_ref − q|",
       .direction = D::lower_is_better},
      {.path = "joint_error.max_norm",
       .unit = "rad",
       .kind = K::number,
       .value = joint_stat<&ES::max_norm>,
       .description = "largest joint error norm",
       .direction = D::lower_is_better},
      {.path = "joint_error.mean_norm",
       .unit = "rad",
       .kind = K::number,
       .value = joint_stat<&ES::mean_norm>,
       .description = "mean joint error norm",
       .direction = D::lower_is_better},
      {.path = "joint_error.final_norm",
       .unit = "rad",
       .kind = K::number,
       .value = joint_stat<&ES::final_norm>,
       .description = "joint error norm at the last frame",
       .direction = D::lower_is_better},
      {.path = "endpoint_error.rms_norm",
       .unit = "m",
       .kind = K::number,
       .value = endpoint_stat<&ES::rms_norm>,
       .description = "RMS over frames of the endpoint error norm |p(q) − p_r|",
       .direction = D::lower_is_better},
      {.path = "endpoint_error.max_norm",
       .unit = "m",
       .kind = K::number,
       .value = endpoint_stat<&ES::max_norm>,
       .description = "largest endpoint error norm",
       .direction = D::lower_is_better},
      {.path = "endpoint_error.mean_norm",
       .unit = "m",
       .kind = K::number,
       .value = endpoint_stat<&ES::mean_norm>,
       .description = "mean endpoint error norm",
       .direction = D::lower_is_better},
      {.path = "endpoint_error.final_norm",
       .unit = "m",
       .kind = K::number,
       .value = endpoint_stat<&ES::final_norm>,
       .description = "endpoint error norm at the last frame",
       .direction = D::lower_is_better},
      {.path = "endpoint.final_error",
       .unit = "m",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.endpoint.final_error); },
       .description = "distance of the final endpoint from the target",
       .direction = D::lower_is_better},
      {.path = "endpoint.reached",
       .unit = "",
       .kind = K::boolean,
       .value = [](const Metrics& m) { return flag(m.endpoint.reached); },
       .description = "the final endpoint is within the tolerance of the target",
       .direction = D::higher_is_better},
      {.path = "endpoint.first_time_within_tolerance",
       .unit = "s",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.endpoint.first_time_within_tolerance); },
       .description = "first time the endpoint came within the tolerance",
       .direction = D::lower_is_better},
      {.path = "endpoint.settle_time",
       .unit = "s",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.endpoint.settle_time); },
       .description = "start of the final stretch within the tolerance",
       .direction = D::lower_is_better},
      {.path = "endpoint.overshoot",
       .unit = "m",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.endpoint.overshoot); },
       .description = "largest distance past the target along the start→target direction",
       .direction = D::lower_is_better},
      {.path = "torque.peak_abs",
       .unit = "N·m",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.torque.peak_abs); },
       .description = "largest |τ| over joints and frames",
       .direction = D::lower_is_better},
      {.path = "torque.rms",
       .unit = "N·m",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.torque.rms); },
       .description = "RMS over frames of |τ|",
       .direction = D::lower_is_better},
      {.path = "torque.integral_squared",
       .unit = "N²·m²·s",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.torque.integral_squared); },
       .description = "∫|τ|² dt",
       .direction = D::lower_is_better},
      {.path = "torque.saturation_fraction",
       .unit = "",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.torque.saturation_fraction); },
       .description = "fraction of frames with a joint at its torque bound",
       .direction = D::lower_is_better},
      {.path = "limits.contacts",
       .unit = "",
       .kind = K::count,
       .value = [](const Metrics& m) { return number(m.limits.contacts); },
       .description = "entries of a joint into one of its limits",
       .direction = D::lower_is_better},
      {.path = "limits.time_at_limit",
       .unit = "s",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.limits.time_at_limit); },
       .description = "time with any joint at a limit",
       .direction = D::lower_is_better},
      {.path = "ik.not_converged",
       .unit = "",
       .kind = K::count,
       .value = [](const Metrics& m) { return number(std::optional<int>(m.ik.not_converged)); },
       .description = "reference samples whose IK did not converge",
       .direction = D::lower_is_better},
      {.path = "ik.max_residual",
       .unit = "m",
       .kind = K::number,
       .value = [](const Metrics& m) { return number(m.ik.max_residual); },
       .description = "largest IK position residual",
       .direction = D::lower_is_better},
      {.path = "ik.retried",
       .unit = "",
       .kind = K::count,
       .value = [](const Metrics& m) { return number(std::optional<int>(m.ik.retried)); },
       .description = "reference samples whose IK was retried from another seed after a limit"},
      {.path = "mpc.solve_time_mean",
       .unit = "s",
       .kind = K::number,
       .value = mpc_stat<&MpcMetrics::solve_time_mean>,
       .description = "mean MPC solve time"},
      {.path = "mpc.solve_time_p95",
       .unit = "s",
       .kind = K::number,
       .value = mpc_stat<&MpcMetrics::solve_time_p95>,
       .description = "95th percentile (nearest rank) of the MPC solve time"},
      {.path = "mpc.solve_time_max",
       .unit = "s",
       .kind = K::number,
       .value = mpc_stat<&MpcMetrics::solve_time_max>,
       .description = "largest MPC solve time"},
      {.path = "mpc.fallbacks",
       .unit = "",
       .kind = K::count,
       .value =
           [](const Metrics& m) {
             return m.mpc ? number(std::optional<int>(m.mpc->fallbacks)) : std::nullopt;
           },
       .description = "MPC steps that fell back to the previous torque",
       .direction = D::lower_is_better},
      {.path = "run.diverged",
       .unit = "",
       .kind = K::boolean,
       .value = [](const Metrics& m) { return flag(m.run.diverged()); },
       .description = "the simulation stopped on a non-finite state or torque",
       .direction = D::lower_is_better},
  };
  return catalogue;
}

const MetricInfo* find_metric(std::string_view path) {
  for (const MetricInfo& m : metric_catalogue())
    if (m.path == path) return &m;
  return nullptr;
}

std::string metric_path_list() {
  std::string list;
  for (const MetricInfo& m : metric_catalogue())
    list += (list.empty() ? "" : ", ") + std::string(m.path);
  return list;
}

const MetricInfo& catalogued_metric(std::string_view path) {
  const MetricInfo* info = find_metric(path);
  if (info == nullptr)
    throw std::invalid_argument("unknown metric '" + std::string(path) +
                                "' (known: " + metric_path_list() + ")");
  return *info;
}

std::optional<MetricValue> metric_value(const Metrics& m, std::string_view path) {
  return catalogued_metric(path).value(m);
}

namespace {

/// Fail at the threshold's place in its file, or at its key in `file` when it was built in code.
[[noreturn]] void fail_at(const ThresholdSpec& t, const std::string& file,
                          const std::string& message) {
  if (!t.where.file.empty()) t.where.fail(message);
  throw io::InputError(file, 0, 0, "report.thresholds." + io::in_quotes(t.metric), message);
}

std::vector<std::string_view> catalogue_paths() {
  std::vector<std::string_view> paths;
  for (const MetricInfo& m : metric_catalogue())
    paths.push_back(m.path);
  return paths;
}

[[noreturn]] void unknown_metric(const ThresholdSpec& t, const std::string& file) {
  const std::vector<std::string_view> matches = io::close_matches(t.metric, catalogue_paths());
  const std::string what = "unknown metric path " + io::in_quotes(t.metric) + "; ";
  if (!matches.empty()) fail_at(t, file, what + io::did_you_mean(matches));
  fail_at(t, file, what + "expected one of: " + metric_path_list());
}

}  // namespace

void check_threshold_metrics(const Scenario& s, const std::string& file) {
  for (const ThresholdSpec& t : s.report.thresholds) {
    const MetricInfo* info = find_metric(t.metric);
    if (info == nullptr) unknown_metric(t, file);
    const bool boolean_bound = t.equals.has_value();
    if (info->kind == MetricKind::boolean && !boolean_bound)
      fail_at(t, file,
              "expected true or false (" + io::in_quotes(t.metric) + " is a boolean metric), got " +
                  format_number(t.max));
    if (is_numeric(info->kind) && boolean_bound)
      fail_at(t, file,
              "expected a number (the largest allowed value of " + io::in_quotes(t.metric) +
                  "), got a boolean (" + (*t.equals ? "true" : "false") + ")");
  }
}

}  // namespace skelarm::report
