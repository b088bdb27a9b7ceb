#include "engine/io/run_record.hpp"

#include <cmath>
#include <type_traits>

#include "engine/io/input_error.hpp"

namespace skelarm::io {

namespace {

/// "a string", "an integer", … for messages.
std::string type_name(const MetaValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) return "a boolean";
        if constexpr (std::is_same_v<T, std::int64_t>) return "an integer";
        if constexpr (std::is_same_v<T, double>) return "a float";
        if constexpr (std::is_same_v<T, std::string>) return "a string";
        if constexpr (std::is_same_v<T, MetaValue::Array>) return "an array";
        return "a table";
      },
      v.value);
}

/// Reads the keys of one [extra.run] table, failing with the key's path.
class RunTableReader {
 public:
  RunTableReader(const MetaValue& table, std::string source)
      : table_(table), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw InputError(source_, 0, 0, "extra.run" + (key.empty() ? "" : "." + key), message);
  }

  std::optional<double> number(const std::string& key) const {
    const MetaValue* v = table_.find(key);
    if (!v) return std::nullopt;
    if (const auto* i = std::get_if<std::int64_t>(&v->value)) return static_cast<double>(*i);
    if (const auto* d = std::get_if<double>(&v->value)) return *d;
    fail(key, "expected a number, got " + type_name(*v));
  }
  std::optional<std::int64_t> integer(const std::string& key) const {
    const MetaValue* v = table_.find(key);
    if (!v) return std::nullopt;
    if (const auto* i = std::get_if<std::int64_t>(&v->value)) return *i;
    fail(key, "expected an integer, got " + type_name(*v));
  }
  template <typename T>
  std::optional<T> get(const std::string& key, const char* expected) const {
    const MetaValue* v = table_.find(key);
    if (!v) return std::nullopt;
    if (const auto* x = std::get_if<T>(&v->value)) return *x;
    fail(key, std::string("expected ") + expected + ", got " + type_name(*v));
  }
  std::optional<Eigen::Vector2d> vector2(const std::string& key) const {
    const MetaValue* v = table_.find(key);
    if (!v) return std::nullopt;
    const auto* a = std::get_if<MetaValue::Array>(&v->value);
    if (!a || a->size() != 2) fail(key, "expected 2 finite numbers [x, y], got " + shape(*v));
    Eigen::Vector2d out;
    for (std::size_t k = 0; k < 2; ++k) {
      const MetaValue& e = (*a)[k];
      const auto* i = std::get_if<std::int64_t>(&e.value);
      const auto* d = std::get_if<double>(&e.value);
      if (!i && !(d && std::isfinite(*d)))
        fail(key, "expected 2 finite numbers [x, y], got " +
                      (d ? std::string("a non-finite number") : type_name(e)) + " at [" +
                      std::to_string(k) + "]");
      out[static_cast<Eigen::Index>(k)] = i ? static_cast<double>(*i) : *d;
    }
    return out;
  }

 private:
  static std::string shape(const MetaValue& v) {
    if (const auto* a = std::get_if<MetaValue::Array>(&v.value))
      return "an array of " + std::to_string(a->size());
    return type_name(v);
  }

  const MetaValue& table_;
  std::string source_;
};

std::optional<RunStatus> read_status(const RunTableReader& r) {
  const std::optional<std::string> text = r.get<std::string>("status", "a string");
  if (!text) return std::nullopt;
  if (*text == to_string(RunStatus::ok)) return RunStatus::ok;
  if (*text == to_string(RunStatus::diverged)) return RunStatus::diverged;
  r.fail("status", "expected \"ok\" or \"diverged\", got \"" + *text + "\"");
}

}  // namespace

RunRecord run_record(const BuiltRun& built, const ControlledRun& run) {
  RunRecord r{.duration = built.options.duration,
              .dt = built.options.dt,
              .gravity = built.plant.gravity(),
              .enforce_limits = built.options.enforce_limits,
              .status = run.status,
              .limit_contacts = static_cast<std::int64_t>(run.limit_contacts),
              .ik_not_converged = static_cast<std::int64_t>(built.ik_health.not_converged),
              .ik_max_residual = built.ik_health.max_residual};
  if (run.status == RunStatus::diverged) {
    r.diverged_at = run.diverged_at;
    r.reason = run.reason;
  }
  return r;
}

MetaValue to_meta(const RunRecord& r) {
  MetaValue t;
  if (r.duration) t["duration"] = *r.duration;
  if (r.dt) t["dt"] = *r.dt;
  if (r.gravity) t["grav_vec"] = MetaValue::Array{r.gravity->x(), r.gravity->y()};
  if (r.enforce_limits) t["enforce_limits"] = *r.enforce_limits;
  if (r.status) t["status"] = to_string(*r.status);
  if (r.diverged_at) t["diverged_at"] = *r.diverged_at;
  if (r.reason) t["reason"] = *r.reason;
  if (r.limit_contacts) t["limit_contacts"] = *r.limit_contacts;
  if (r.ik_not_converged) t["ik_not_converged"] = *r.ik_not_converged;
  if (r.ik_max_residual) t["ik_max_residual"] = *r.ik_max_residual;
  return t;
}

std::optional<RunRecord> read_run_record(const MetaValue& extra, const std::string& source) {
  const MetaValue* run = extra.find("run");
  if (!run) return std::nullopt;
  const RunTableReader r(*run, source);
  if (!run->is_table()) r.fail("", "expected a table, got " + type_name(*run));
  return RunRecord{.duration = r.number("duration"),
                   .dt = r.number("dt"),
                   .gravity = r.vector2("grav_vec"),
                   .enforce_limits = r.get<bool>("enforce_limits", "true or false"),
                   .status = read_status(r),
                   .diverged_at = r.number("diverged_at"),
                   .reason = r.get<std::string>("reason", "a string"),
                   .limit_contacts = r.integer("limit_contacts"),
                   .ik_not_converged = r.integer("ik_not_converged"),
                   .ik_max_residual = r.number("ik_max_residual")};
}

}  // namespace skelarm::io
