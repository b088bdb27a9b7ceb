#include "report/metrics_json.hpp"

#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include "report/metric_catalogue.hpp"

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

/// A metric value as metrics.json writes it: counts as integers, NaN and infinity as null.
json metric_json(MetricKind kind, const std::optional<MetricValue>& v) {
  if (!v) return nullptr;
  if (const bool* b = std::get_if<bool>(&*v)) return *b;
  const double d = std::get<double>(*v);
  if (kind == MetricKind::count && std::isfinite(d)) return static_cast<std::int64_t>(d);
  return number(d);
}

/// One block of metrics.json ("endpoint", "torque", …): its keys in document order, the
/// catalogued ones read through the catalogue, any catalogued metric of the block not placed
/// explicitly appended at the end (so a new catalogue line shows up without touching this file).
class Block {
 public:
  Block(const Metrics& m, std::string group) : m_(m), group_(std::move(group)) {}

  /// A key that is not a catalogued metric.
  Block& put(const char* key, json value) {
    j_[key] = std::move(value);
    return *this;
  }
  /// The catalogued metric group.key.
  Block& metric(const char* key) {
    place(catalogued_metric(group_ + "." + key));
    return *this;
  }
  json finish() {
    for (const MetricInfo& info : metric_catalogue())
      if (info.path.size() > group_.size() && info.path.substr(0, group_.size()) == group_ &&
          info.path[group_.size()] == '.' && !placed_.count(info.path))
        place(info);
    return std::move(j_);
  }

 private:
  void place(const MetricInfo& info) {
    j_[std::string(info.path.substr(group_.size() + 1))] = metric_json(info.kind, info.value(m_));
    placed_.insert(info.path);
  }

  const Metrics& m_;
  std::string group_;
  json j_ = json::object();
  std::set<std::string_view> placed_;
};

json context_block(const Metrics& m) {
  const ReportContext& c = m.context;
  json wall = json::object();
  for (const auto& [stage, seconds] : c.wall_time_s)
    wall[stage] = number(seconds);
  return {{"scenario", c.scenario},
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
}

json run_block(const Metrics& m) {
  const RunMetrics& r = m.run;
  return Block(m, "run")
      .put("status", r.status_name())
      .metric("diverged")
      .put("reason", r.reason)
      .put("diverged_at", number(r.diverged_at))
      .put("controller", r.controller)
      .put("task", r.task)
      .put("frames", r.frames)
      .put("duration", number(r.duration))
      .put("dt", number(r.dt))
      .put("final_time", number(r.final_time))
      .finish();
}

json error_block(const Metrics& m, const char* group, const TrackingError& e,
                 const char* per_name) {
  const ErrorStatistics* s = e.stats ? &*e.stats : nullptr;
  const auto field = [&](double ErrorStatistics::*member) {
    return s ? number(s->*member) : json(nullptr);
  };
  return Block(m, group)
      .metric("rms_norm")
      .metric("max_norm")
      .metric("mean_norm")
      .metric("final_norm")
      .put("iae", field(&ErrorStatistics::iae))
      .put("ise", field(&ErrorStatistics::ise))
      .put("itae", field(&ErrorStatistics::itae))
      .put(per_name, {{"columns", e.columns},
                      {"rms", s ? numbers(s->rms) : json(nullptr)},
                      {"max_abs", s ? numbers(s->max_abs) : json(nullptr)}})
      .finish();
}

json endpoint_block(const Metrics& m) {
  const EndpointMetrics& e = m.endpoint;
  return Block(m, "endpoint")
      .put("start", point(e.start))
      .put("final", point(e.final))
      .put("target", point(e.target))
      .metric("final_error")
      .put("tolerance", number(e.tolerance))
      .metric("reached")
      .metric("first_time_within_tolerance")
      .metric("settle_time")
      .metric("overshoot")
      .put("min_error", number(e.min_error))
      .finish();
}

json torque_block(const Metrics& m) {
  const TorqueMetrics& t = m.torque;
  return Block(m, "torque")
      .metric("peak_abs")
      .metric("rms")
      .metric("integral_squared")
      .metric("saturation_fraction")
      .put("tau_max", numbers(t.tau_max))
      .put("per_joint", {{"columns", t.columns},
                         {"peak_abs", numbers(t.peak_abs_per_joint)},
                         {"rms", numbers(t.rms_per_joint)}})
      .finish();
}

json limits_block(const Metrics& m) {
  const LimitMetrics& l = m.limits;
  return Block(m, "limits")
      .metric("contacts")
      .metric("time_at_limit")
      .put("per_joint_contacts", l.contacts ? json(l.per_joint_contacts) : json(nullptr))
      .finish();
}

json ik_block(const Metrics& m) {
  return Block(m, "ik")
      .put("samples", integer(m.ik.samples))
      .metric("not_converged")
      .metric("max_residual")
      .metric("retried")
      .finish();
}

json mpc_block(const Metrics& m) {
  if (!m.mpc) return nullptr;
  const MpcMetrics& p = *m.mpc;
  json counts = json::object();
  for (const auto& [code, frames] : p.status_counts)
    counts[std::to_string(code)] = frames;
  return Block(m, "mpc")
      .put("solves", p.solves)
      .metric("solve_time_mean")
      .metric("solve_time_p95")
      .metric("solve_time_max")
      .put("evaluations_mean", number(p.evaluations_mean))
      .put("status_counts", counts)
      .metric("fallbacks")
      .put("max_violation", number(p.max_violation))
      .finish();
}

json thresholds_block(const std::vector<ThresholdResult>& results) {
  json thresholds = json::array();
  for (const ThresholdResult& res : results) {
    const Threshold& th = res.threshold;
    thresholds.push_back(
        {{"metric", th.metric},
         {"op", to_string(th.op)},
         {"bound", th.op == Threshold::Op::le ? number(th.bound) : json(th.bool_bound)},
         {"value", metric_json(MetricKind::number, res.value)},  // counts as checked: doubles
         {"passed", res.passed},
         {"message", res.message},
         {"source", th.source}});
  }
  return thresholds;
}

}  // namespace

json to_json(const Metrics& m, const std::vector<ThresholdResult>& results) {
  return to_json(m, results, nullptr);
}

json to_json(const Metrics& m, const std::vector<ThresholdResult>& results,
             const BaselineOutcome* baseline) {
  json j;
  j["schema_version"] = kMetricsSchemaVersion;
  j["context"] = context_block(m);
  j["run"] = run_block(m);
  j["joint_error"] = error_block(m, "joint_error", m.joint_error, "per_joint");
  j["endpoint_error"] = error_block(m, "endpoint_error", m.endpoint_error, "per_axis");
  j["endpoint"] = endpoint_block(m);
  j["torque"] = torque_block(m);
  j["limits"] = limits_block(m);
  j["ik"] = ik_block(m);
  j["mpc"] = mpc_block(m);
  json unavailable = json::object();
  for (const auto& [path, why] : m.unavailable)
    unavailable[path] = why;
  j["unavailable"] = unavailable;
  j["thresholds"] = thresholds_block(results);
  if (baseline) j["baseline"] = baseline_json(*baseline);
  j["passed"] = overall_passed(m, results) && (!baseline || baseline_passed(baseline->results));
  return j;
}

}  // namespace skelarm::report
