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
  c.horizon = int_or(t, "horizon", c.horizon, Rule::at_least(1));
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

}  // namespace

ControllerSpec read_controller(TableReader& t, std::size_t n) {
  ControllerSpec c;
  const ControllerType type = controller_types().required(t, "type");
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
