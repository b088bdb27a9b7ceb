#include "report/compare.hpp"

#include <algorithm>
#include <cmath>

#include "engine/base/text.hpp"
#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

namespace skelarm::report {

using Json = nlohmann::ordered_json;

namespace {

bool same(double a, double b) {
  return std::abs(a - b) <= kSameTaskTolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

std::string pair_text(double x, double y) {
  return "(" + format_number(x) + ", " + format_number(y) + ")";
}

std::string versus(double a, double b) {
  return format_number(a) + " vs " + format_number(b);
}

// "link 2 length 0.5 vs 0.45": the first link parameter that differs.
std::optional<std::string> link_difference(int i, const Link& a, const Link& b) {
  const std::string link = "link " + std::to_string(i + 1) + " ";
  const std::pair<const char*, double Link::*> scalars[] = {{"length", &Link::length},
                                                            {"mass", &Link::mass},
                                                            {"inertia", &Link::inertia},
                                                            {"lower limit", &Link::q_min},
                                                            {"upper limit", &Link::q_max}};
  for (const auto& [name, member] : scalars)
    if (a.*member != b.*member) return link + name + " " + versus(a.*member, b.*member);
  if (a.com != b.com)
    return link + "COM " + pair_text(a.com.x(), a.com.y()) + " vs " +
           pair_text(b.com.x(), b.com.y());
  return std::nullopt;
}

std::optional<std::string> arm_difference(const ArmModel& a, const ArmModel& b) {
  if (a.dof() != b.dof()) return std::to_string(a.dof()) + " links vs " + std::to_string(b.dof());
  if (a.base_length() != b.base_length())
    return "base length " + versus(a.base_length(), b.base_length());
  for (int i = 0; i < a.dof(); ++i)
    if (auto d = link_difference(i, a.link(i), b.link(i))) return d;
  if (a.gravity() != b.gravity())
    return "gravity " + pair_text(a.gravity().x(), a.gravity().y()) + " vs " +
           pair_text(b.gravity().x(), b.gravity().y());
  return std::nullopt;
}

std::string at_time(double t) {
  return " at t = " + format_number(t) + " s: ";
}

std::optional<std::string> reference_difference(const TaskSignature& a, const TaskSignature& b) {
  const bool ta = !a.task_reference.empty(), tb = !b.task_reference.empty();
  if (ta != tb)
    return std::string(ta ? "a task-space reference" : "no task-space reference") + " vs " +
           (tb ? "a task-space reference" : "none");
  if (ta) {
    for (std::size_t k = 0; k < a.task_reference.size() && k < b.task_reference.size(); ++k) {
      const Eigen::Vector2d &p = a.task_reference[k], &q = b.task_reference[k];
      if (!same(p.x(), q.x()) || !same(p.y(), q.y()))
        return "reference p_r" + at_time(a.time[k]) + pair_text(p.x(), p.y()) + " vs " +
               pair_text(q.x(), q.y());
    }
    return std::nullopt;
  }
  const Eigen::MatrixXd &qa = a.joint_reference, &qb = b.joint_reference;
  if (qa.rows() == 0 || qb.rows() == 0) {
    if (qa.rows() == qb.rows()) return std::nullopt;  // neither has a reference to compare
    return std::string(qa.rows() ? "a joint reference q_ref" : "no joint reference") + " vs " +
           (qb.rows() ? "a joint reference q_ref" : "none");
  }
  if (qa.cols() != qb.cols() || qa.rows() != qb.rows())
    return "q_ref of " + std::to_string(qa.cols()) + " joints vs " + std::to_string(qb.cols());
  for (Eigen::Index k = 0; k < qa.rows(); ++k)
    for (Eigen::Index j = 0; j < qa.cols(); ++j)
      if (!same(qa(k, j), qb(k, j)))
        return "joint reference q_ref" + at_time(a.time[static_cast<std::size_t>(k)]) + "joint " +
               std::to_string(j + 1) + " " + versus(qa(k, j), qb(k, j));
  return std::nullopt;
}

const Json* metric_at(const CompareRun& run, std::string_view path) {
  const Json* v = run.metrics.is_object() ? find_path(run.metrics, path) : nullptr;
  return v && (v->is_number() || v->is_boolean()) ? v : nullptr;
}

// A value on the scale the direction ranks: numbers as they are, booleans as 0 / 1.
double rank_value(const Json& v) {
  return v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>();
}

std::string text_at(const Json& doc, std::string_view path) {
  const Json* v = doc.is_object() ? find_path(doc, path) : nullptr;
  return v && v->is_string() ? v->get<std::string>() : std::string{};
}

Json direction_json(MetricDirection d) {
  switch (d) {
    case MetricDirection::lower_is_better:
      return "lower";
    case MetricDirection::higher_is_better:
      return "higher";
    case MetricDirection::none:
      break;
  }
  return nullptr;
}

// The context of the first run that has one.
Json context_of(const std::vector<CompareRun>& runs) {
  for (const CompareRun& run : runs)
    if (Json c = program_context(run.metrics); !c.empty()) return c;
  return Json::object();
}

Json runs_json(const std::vector<CompareRun>& runs) {
  Json out = Json::array();
  for (const CompareRun& run : runs)
    out.push_back({{"label", run.label},
                   {"dir", run.dir.generic_string()},
                   {"scenario", text_at(run.metrics, "context.scenario")},
                   {"controller", text_at(run.metrics, "run.controller")},
                   {"passed", run_passed(run)}});
  return out;
}

}  // namespace

std::optional<std::string> task_difference(const TaskSignature& a, const TaskSignature& b) {
  if (auto d = arm_difference(a.arm, b.arm)) return d;
  if (a.time.size() != b.time.size())
    return std::to_string(a.time.size()) + " log samples vs " + std::to_string(b.time.size());
  for (std::size_t k = 0; k < a.time.size(); ++k)
    if (!same(a.time[k], b.time[k]))
      return "log sample " + std::to_string(k + 1) + " time " + versus(a.time[k], b.time[k]);
  return reference_difference(a, b);
}

Json program_context(const Json& metrics) {
  Json context = Json::object();
  const Json* c = metrics.is_object() ? find_path(metrics, "context") : nullptr;
  if (!c || !c->is_object()) return context;
  for (const char* key : {"program", "version", "git_revision", "build_type"})
    context[key] = c->contains(key) ? (*c)[key] : Json(nullptr);
  return context;
}

bool run_passed(const CompareRun& run) {
  return run.metrics.is_object() && run.metrics.value("passed", false);
}

std::vector<std::vector<std::size_t>> best_runs(const std::vector<CompareRun>& runs) {
  const auto& catalogue = metric_catalogue();
  std::vector<std::vector<std::size_t>> best(catalogue.size());
  for (std::size_t m = 0; m < catalogue.size(); ++m) {
    const MetricDirection d = catalogue[m].direction;
    if (d == MetricDirection::none) continue;
    const double sign = d == MetricDirection::lower_is_better ? 1.0 : -1.0;
    std::optional<double> top;  // the best value, as sign · value (lower is better)
    int count = 0;
    for (const CompareRun& run : runs)
      if (const Json* v = metric_at(run, catalogue[m].path)) {
        ++count;
        if (!top || sign * rank_value(*v) < *top) top = sign * rank_value(*v);
      }
    if (count < 2) continue;  // one value is no comparison
    // Exact equality is the tie: equal results print, and so read back, equal.
    for (std::size_t r = 0; r < runs.size(); ++r)
      if (const Json* v = metric_at(runs[r], catalogue[m].path); v && sign * rank_value(*v) == *top)
        best[m].push_back(r);
  }
  return best;
}

Json compare_json(const std::vector<CompareRun>& runs) {
  const auto& catalogue = metric_catalogue();
  const auto best = best_runs(runs);
  Json out = Json::object();
  out["schema_version"] = 1;
  out["context"] = context_of(runs);
  out["passed"] = std::all_of(runs.begin(), runs.end(), run_passed);
  out["runs"] = runs_json(runs);
  Json metrics = Json::array();
  Json best_json = Json::object();
  for (std::size_t m = 0; m < catalogue.size(); ++m) {
    Json values = Json::object();
    for (const CompareRun& run : runs) {
      const Json* v = metric_at(run, catalogue[m].path);
      values[run.label] = v ? *v : Json(nullptr);
    }
    Json labels = Json::array();
    for (const std::size_t r : best[m])
      labels.push_back(runs[r].label);
    if (catalogue[m].direction != MetricDirection::none)
      best_json[std::string(catalogue[m].path)] = labels;
    metrics.push_back({{"path", catalogue[m].path},
                       {"unit", catalogue[m].unit},
                       {"direction", direction_json(catalogue[m].direction)},
                       {"values", std::move(values)},
                       {"best", std::move(labels)}});
  }
  out["metrics"] = std::move(metrics);
  out["best"] = std::move(best_json);
  return out;
}

}  // namespace skelarm::report
