// [controller] of a scenario file: the per-type readers of the gains and the model error, and
// the hints for keys of other controller types.

#include <optional>
#include <vector>

#include "engine/io/detail/section_reader.hpp"

namespace skelarm::io::detail {
namespace {

/// kp and kd of the PD-type controllers (their defaults are the struct's).
template <class Gains>
void read_settings(TableReader& t, std::size_t n, Gains& c) {
  c.kp = gains_or(t, "kp", c.kp, n, Rule::non_negative());
  c.kd = gains_or(t, "kd", c.kd, n, Rule::non_negative());
}

void read_settings(TableReader& t, std::size_t n, MpcSettings& c) {
  c.horizon = int_or(t, "horizon", c.horizon, Rule::between(1, kMaxMpcHorizon));
  c.q_weight = gains_or(t, "q_weight", c.q_weight, n, Rule::non_negative());
  c.dq_weight = gains_or(t, "dq_weight", c.dq_weight, n, Rule::non_negative());
  c.tau_weight = t.number_or("tau_weight", c.tau_weight, Rule::non_negative());
  c.terminal_weight = gains_or(t, "terminal_weight", c.terminal_weight, n, Rule::non_negative());
  c.tau_max = gains_or(t, "tau_max", c.tau_max, n, Rule::positive());
  c.limit_weight = t.number_or("limit_weight", c.limit_weight, Rule::non_negative());
  c.max_iter = int_or(t, "max_iter", c.max_iter, Rule::at_least(1));
  c.hard_limits = t.boolean_or("hard_limits", c.hard_limits);
  c.endpoint_weight = t.number_or("endpoint_weight", c.endpoint_weight, Rule::non_negative());
}

// The endpoint controllers: scalar gains (the spec's ranges; the engine checks them again).

/// In (0, 1]: the fixed shaping ratio r.
Rule ratio_rule() {
  return {.lo = 0.0, .hi = 1.0, .lo_bound = Rule::Bound::open, .hi_bound = Rule::Bound::closed};
}
/// In (0, 1): the smallest adaptive ratio epsilon.
Rule open_unit_rule() {
  return {.lo = 0.0, .hi = 1.0, .lo_bound = Rule::Bound::open, .hi_bound = Rule::Bound::open};
}

double gain_or(TableReader& t, std::string_view key, double fallback) {
  return t.number_or(key, fallback, Rule::non_negative());
}

/// k_task, d_task, c_joint, t1 and t2 of the shaping controllers.
template <class Shaping>
void read_spring_and_lags(TableReader& t, Shaping& c) {
  c.k_task = gain_or(t, "k_task", c.k_task);
  c.d_task = gain_or(t, "d_task", c.d_task);
  c.c_joint = gain_or(t, "c_joint", c.c_joint);
  c.t1 = t.number_or("t1", c.t1, Rule::positive());
  c.t2 = t.number_or("t2", c.t2, Rule::positive());
}

void read_settings(TableReader& t, std::size_t, VirtualSpringDamperSettings& c) {
  c.k_task = gain_or(t, "k_task", c.k_task);
  c.d_task = gain_or(t, "d_task", c.d_task);
  c.c_joint = gain_or(t, "c_joint", c.c_joint);
}

void read_settings(TableReader& t, std::size_t, TimeVaryingStiffnessSettings& c) {
  c.k0 = gain_or(t, "k0", c.k0);
  c.alpha = gain_or(t, "alpha", c.alpha);
  c.zeta1 = gain_or(t, "zeta1", c.zeta1);
  c.c_joint = gain_or(t, "c_joint", c.c_joint);
}

void read_settings(TableReader& t, std::size_t, OnlineShapingSettings& c) {
  read_spring_and_lags(t, c);
  c.r = t.number_or("r", c.r, ratio_rule());
}

void read_settings(TableReader& t, std::size_t, PositionDependentShapingSettings& c) {
  read_spring_and_lags(t, c);
  c.a = t.number_or("a", c.a, Rule::positive());
}

void read_settings(TableReader& t, std::size_t, AdaptiveShapingSettings& c) {
  read_spring_and_lags(t, c);
  c.epsilon = t.number_or("epsilon", c.epsilon, open_unit_rule());
  c.t_adapt = t.number_or("t_adapt", c.t_adapt, Rule::positive());
}

/// An endpoint controller drives the tip to the task's target: the task must have one.
void check_task_has_target(TableReader& t, ControllerType type, TaskType task) {
  if (!is_endpoint_controller(type) || task == TaskType::reaching ||
      task == TaskType::multi_target_reaching)
    return;
  t.fail("type", "controller type " + in_quotes(to_string(type)) +
                     " is an endpoint (reaching) controller and needs a task with a target "
                     "(reaching, multi_target_reaching), got task type " +
                     in_quotes(to_string(task)));
}

}  // namespace

ControllerSpec read_controller(TableReader& t, std::size_t n, TaskType task) {
  ControllerSpec c;
  const ControllerType type = controller_types().required(t, "type");
  check_task_has_target(t, type, task);
  c.settings = default_alternative<ControllerSettings>(static_cast<std::size_t>(type));
  std::visit([&](auto& settings) { read_settings(t, n, settings); }, c.settings);
  if (std::optional<TableReader> m = t.optional_table("model_error")) {
    ModelError& e = c.model_error;
    e.mass_scale = m->number_or("mass_scale", e.mass_scale, Rule::positive());
    e.inertia_scale = m->number_or("inertia_scale", e.inertia_scale, Rule::positive());
    m->finish();
  }
  finish_with_hints(t, other_type_hints<ControllerSettings>(type, "controller type"));
  return c;
}

}  // namespace skelarm::io::detail
