#include "engine/sim/run_spec.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace skelarm {
namespace {

template <class E, std::size_t N>
E parse_enum(std::string_view name, const char* what, const std::pair<const char*, E> (&table)[N]) {
  std::string valid;
  for (const auto& [n, e] : table) {
    if (name == n) return e;
    valid += (valid.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("unknown " + std::string(what) + " '" + std::string(name) +
                              "' (expected one of " + valid + ")");
}

template <class E, std::size_t N>
const char* enum_name(E e, const std::pair<const char*, E> (&table)[N]) {
  for (const auto& [n, v] : table)
    if (v == e) return n;
  return "?";
}

constexpr std::pair<const char*, TaskType> kTaskTypes[] = {
    {"reaching", TaskType::reaching},
    {"multi_target_reaching", TaskType::multi_target_reaching},
    {"periodic_curve", TaskType::periodic_curve},
    {"trajectory_tracking", TaskType::trajectory_tracking},
    {"joint_trajectory_tracking", TaskType::joint_trajectory_tracking},
    {"joint_reaching", TaskType::joint_reaching}};
constexpr std::pair<const char*, Conversion> kConversions[] = {
    {"ik", Conversion::ik}, {"resolved_rate", Conversion::resolved_rate}};
constexpr std::pair<const char*, ReferenceInterpolation> kReferenceInterpolations[] = {
    {"linear", ReferenceInterpolation::linear}, {"cubic", ReferenceInterpolation::cubic}};
constexpr std::pair<const char*, Interpolator> kInterpolators[] = {
    {"linear", Interpolator::linear},
    {"cubic_spline", Interpolator::cubic_spline},
    {"lagrange", Interpolator::lagrange}};
constexpr std::pair<const char*, ControllerType> kControllers[] = {
    {"computed_torque", ControllerType::computed_torque},
    {"inverse_dynamics_pd", ControllerType::inverse_dynamics_pd},
    {"joint_pd", ControllerType::joint_pd},
    {"mpc", ControllerType::mpc},
    {"virtual_spring_damper", ControllerType::virtual_spring_damper},
    {"time_varying_stiffness", ControllerType::time_varying_stiffness},
    {"online_shaping", ControllerType::online_shaping},
    {"position_dependent_shaping", ControllerType::position_dependent_shaping},
    {"adaptive_shaping", ControllerType::adaptive_shaping}};

// The enumerations name the variants' alternatives, in order.
static_assert(std::size(kTaskTypes) == std::variant_size_v<TaskSettings>);
static_assert(std::size(kControllers) == std::variant_size_v<ControllerSettings>);
static_assert(std::size(kConversions) == std::variant_size_v<JointConversion>);

}  // namespace

const char* to_string(TaskType type) {
  return enum_name(type, kTaskTypes);
}
TaskType parse_task_type(std::string_view name) {
  return parse_enum(name, "task type", kTaskTypes);
}
const char* to_string(Conversion c) {
  return enum_name(c, kConversions);
}
Conversion parse_conversion(std::string_view name) {
  return parse_enum(name, "conversion", kConversions);
}
const char* to_string(ReferenceInterpolation i) {
  return enum_name(i, kReferenceInterpolations);
}
ReferenceInterpolation parse_reference_interpolation(std::string_view name) {
  return parse_enum(name, "reference interpolation", kReferenceInterpolations);
}
const char* to_string(Interpolator i) {
  return enum_name(i, kInterpolators);
}
Interpolator parse_interpolator(std::string_view name) {
  return parse_enum(name, "interpolator", kInterpolators);
}
const char* to_string(ControllerType type) {
  return enum_name(type, kControllers);
}
ControllerType parse_controller_type(std::string_view name) {
  return parse_enum(name, "controller type", kControllers);
}
bool is_endpoint_controller(ControllerType type) {
  return type >= ControllerType::virtual_spring_damper;
}

}  // namespace skelarm
