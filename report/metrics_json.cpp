#include "report/metrics_json.hpp"

#include <cmath>
#include <string>

namespace skelarm::report {

namespace {

using json = nlohmann::ordered_json;

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
json number(const std::optional<double>& v) {
  return v ? number(*v) : json(nullptr);
}
json integer(const std::optional<int>& v) {
  return v ? json(*v) : json(nullptr);
}

json numbers(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  json a = json::array();
  for (double x : v)
    a.push_back(number(x));
  return a;
}

json point(const std::optional<Eigen::Vector2d>& p) {
  if (!p) return nullptr;
  return json::array({number(p->x()), number(p->y())});
}

json error_block(const TrackingError& e, const char* per_name) {
  const ErrorStatistics* s = e.stats ? &*e.stats : nullptr;
  const auto field = [&](double ErrorStatistics::*member) {
    return s ? number(s->*member) : json(nullptr);
  };
  json j;
  j["rms_norm"] = field(&ErrorStatistics::rms_norm);
  j["max_norm"] = field(&ErrorStatistics::max_norm);
  j["mean_norm"] = field(&ErrorStatistics::mean_norm);
  j["final_norm"] = field(&ErrorStatistics::final_norm);
  j["iae"] = field(&ErrorStatistics::iae);
  j["ise"] = field(&ErrorStatistics::ise);
  j["itae"] = field(&ErrorStatistics::itae);
  j[per_name] = {{"columns", e.columns},
                 {"rms", s ? numbers(s->rms) : json(nullptr)},
                 {"max_abs", s ? numbers(s->max_abs) : json(nullptr)}};
  return j;
}

json metric_json(const std::optional<MetricValue>& v) {
  if (!v) return nullptr;
  if (const bool* b = std::get_if<bool>(&*v)) return *b;
  return number(std::get<double>(*v));
}

}  // namespace

json to_json(const Metrics& m, const std::vector<ThresholdResult>& results) {
  json j;
  j["schema_version"] = kMetricsSchemaVersion;

  const ReportContext& c = m.context;
  json wall = json::object();
  for (const auto& [stage, seconds] : c.wall_time_s)
    wall[stage] = number(seconds);
  j["context"] = {{"scenario", c.scenario},
                  {"scenario_sha256", m.scenario_sha256},
                  {"program", "skelarm"},
                  {"version", c.version},
                  {"git_revision", c.git_revision},
                  {"build_type", c.build_type},
                  {"renderer", c.renderer ? json(*c.renderer) : json(nullptr)},
                  {"log_file", c.log_file ? json(*c.log_file) : json(nullptr)},
                  {"producer", c.producer},
                  {"created_at", c.created_at},
                  {"wall_time_s", wall}};

  const RunMetrics& r = m.run;
  j["run"] = {{"status", to_string(r.status)},
              {"diverged", r.diverged()},
              {"reason", r.reason},
              {"diverged_at", number(r.diverged_at)},
              {"controller", r.controller},
              {"task", r.task},
              {"frames", r.frames},
              {"duration", number(r.duration)},
              {"dt", number(r.dt)},
              {"final_time", number(r.final_time)}};

  j["joint_error"] = error_block(m.joint_error, "per_joint");
  j["endpoint_error"] = error_block(m.endpoint_error, "per_axis");

  const EndpointMetrics& e = m.endpoint;
  j["endpoint"] = {{"start", point(e.start)},
                   {"final", point(e.final)},
                   {"target", point(e.target)},
                   {"final_error", number(e.final_error)},
                   {"tolerance", number(e.tolerance)},
                   {"reached", e.reached ? json(*e.reached) : json(nullptr)},
                   {"first_time_within_tolerance", number(e.first_time_within_tolerance)},
                   {"settle_time", number(e.settle_time)},
                   {"overshoot", number(e.overshoot)},
                   {"min_error", number(e.min_error)}};

  const TorqueMetrics& t = m.torque;
  j["torque"] = {{"peak_abs", number(t.peak_abs)},
                 {"rms", number(t.rms)},
                 {"integral_squared", number(t.integral_squared)},
                 {"saturation_fraction", number(t.saturation_fraction)},
                 {"tau_max", numbers(t.tau_max)},
                 {"per_joint",
                  {{"columns", t.columns},
                   {"peak_abs", numbers(t.peak_abs_per_joint)},
                   {"rms", numbers(t.rms_per_joint)}}}};

  const LimitMetrics& l = m.limits;
  j["limits"] = {{"contacts", integer(l.contacts)},
                 {"time_at_limit", number(l.time_at_limit)},
                 {"per_joint_contacts", l.contacts ? json(l.per_joint_contacts) : json(nullptr)}};

  j["ik"] = {{"samples", integer(m.ik.samples)},
             {"not_converged", m.ik.not_converged},
             {"max_residual", number(m.ik.max_residual)}};

  if (m.mpc) {
    const MpcMetrics& p = *m.mpc;
    json counts = json::object();
    for (const auto& [code, frames] : p.status_counts)
      counts[std::to_string(code)] = frames;
    j["mpc"] = {{"solves", p.solves},
                {"solve_time_mean", number(p.solve_time_mean)},
                {"solve_time_p95", number(p.solve_time_p95)},
                {"solve_time_max", number(p.solve_time_max)},
                {"evaluations_mean", number(p.evaluations_mean)},
                {"status_counts", counts},
                {"fallbacks", p.fallbacks},
                {"max_violation", number(p.max_violation)}};
  } else {
    j["mpc"] = nullptr;
  }

  json unavailable = json::object();
  for (const auto& [path, why] : m.unavailable)
    unavailable[path] = why;
  j["unavailable"] = unavailable;

  json thresholds = json::array();
  for (const ThresholdResult& res : results) {
    const Threshold& th = res.threshold;
    thresholds.push_back(
        {{"metric", th.metric},
         {"op", to_string(th.op)},
         {"bound", th.op == Threshold::Op::le ? number(th.bound) : json(th.bool_bound)},
         {"value", metric_json(res.value)},
         {"passed", res.passed},
         {"message", res.message},
         {"source", th.source}});
  }
  j["thresholds"] = thresholds;
  j["passed"] = overall_passed(m, results);
  return j;
}

}  // namespace skelarm::report
