#include "engine/control/reference_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/base/text.hpp"

namespace skelarm {

namespace {

void check_positive(const char* controller, const char* name, double value) {
  if (!std::isfinite(value) || value <= 0)
    throw std::invalid_argument(std::string(controller) + ": " + name +
                                " must be finite and > 0, got " + format_number(value));
}

void check_shaping(const char* controller, double k_task, double d_task, double c_joint, double t1,
                   double t2, const ReachingTiming& timing) {
  check_nonnegative(controller, "k_task", k_task);
  check_nonnegative(controller, "d_task", d_task);
  check_nonnegative(controller, "c_joint", c_joint);
  check_positive(controller, "t1", t1);
  check_positive(controller, "t2", t2);
  check_positive(controller, "dt", timing.dt);
}

// The spring-damper part of the derived settings, as the fixed-ratio controller's settings.
template <class Settings>
OnlineShapingSettings common_settings(const Settings& s) {
  return {.k_task = s.k_task, .d_task = s.d_task, .c_joint = s.c_joint, .t1 = s.t1, .t2 = s.t2};
}

}  // namespace

double shaping_ratio(double d, double a) {
  const double r = 0.5 * (std::sqrt((d - 1.0) * (d - 1.0) + 4.0 * a) - (d - 1.0));
  return std::clamp(r, 0.0, 1.0);
}

double adaptive_shaping_ratio(double distance, double apparent_distance, double epsilon) {
  if (apparent_distance < 1e-12) return 1.0;
  return std::clamp(1.0 - (1.0 - epsilon) * distance / apparent_distance, epsilon, 1.0);
}

OnlineShaping::OnlineShaping(ArmModel model, const Eigen::Vector2d& target,
                             const OnlineShapingSettings& s, const ReachingTiming& timing)
    : OnlineShaping(std::move(model), target, s, timing, "online_shaping") {
  if (!std::isfinite(s.r) || s.r <= 0 || s.r > 1)
    throw std::invalid_argument("online_shaping: r must be in (0, 1], got " + format_number(s.r));
}

void OnlineShaping::reset(double /*t*/, const RobotState& state) {
  start_ = endpoint_of(state);
  last_endpoint_ = start_;
  lag1_ = start_;
  equilibrium_ = start_;
  updates_ = 0;
}

OnlineShaping::OnlineShaping(ArmModel model, const Eigen::Vector2d& target,
                             const OnlineShapingSettings& s, const ReachingTiming& timing,
                             const char* type)
    : EndpointController(std::move(model), target, s.d_task, s.c_joint),
      settings_(s),
      timing_(timing) {
  check_shaping(type, s.k_task, s.d_task, s.c_joint, s.t1, s.t2, timing);
}

double OnlineShaping::ratio(const Eigen::Vector2d& /*p*/) {
  return settings_.r;
}

void OnlineShaping::update(double /*t*/, const RobotState& state) {
  // The reference implementation does not advance the shaper at the final frame.
  if (timing_.steps >= 0 && updates_ >= timing_.steps) return;
  ++updates_;
  const Eigen::Vector2d p = endpoint_of(state);
  last_endpoint_ = p;
  const double r = ratio(p);
  // u = r p* + (1 − r) p;  x1 += Δt/T1 (u − x1);  p_s += Δt/T2 (x1 − p_s)
  const Eigen::Vector2d u = r * target_ + (1.0 - r) * p;
  lag1_ += (timing_.dt / settings_.t1) * (u - lag1_);
  equilibrium_ += (timing_.dt / settings_.t2) * (lag1_ - equilibrium_);
}

PositionDependentShaping::PositionDependentShaping(ArmModel model, const Eigen::Vector2d& target,
                                                   const PositionDependentShapingSettings& s,
                                                   const ReachingTiming& timing)
    : OnlineShaping(std::move(model), target, common_settings(s), timing,
                    "position_dependent_shaping"),
      a_(s.a) {
  check_positive("position_dependent_shaping", "a", s.a);
}

double PositionDependentShaping::ratio(const Eigen::Vector2d& p) {
  // d = |p* − p| / |p* − p_0|
  return shaping_ratio((target_ - p).norm() / (target_ - start_).norm(), a_);
}

AdaptiveShaping::AdaptiveShaping(ArmModel model, const Eigen::Vector2d& target,
                                 const AdaptiveShapingSettings& s, const ReachingTiming& timing)
    : OnlineShaping(std::move(model), target, common_settings(s), timing, "adaptive_shaping"),
      epsilon_(s.epsilon),
      t_adapt_(s.t_adapt) {
  if (!std::isfinite(s.epsilon) || s.epsilon <= 0 || s.epsilon >= 1)
    throw std::invalid_argument("adaptive_shaping: epsilon must be in (0, 1), got " +
                                format_number(s.epsilon));
  check_positive("adaptive_shaping", "t_adapt", s.t_adapt);
}

void AdaptiveShaping::reset(double t, const RobotState& state) {
  OnlineShaping::reset(t, state);
  apparent_ = start_;
}

double AdaptiveShaping::ratio(const Eigen::Vector2d& p) {
  const double distance = (target_ - p).norm();
  double apparent_distance = (target_ - apparent_).norm();
  // Rapid adaptation: restart from p when it left the current reaching region (|p* − p_a| is
  // then |p* − p|, the same operations on the same values).
  if (distance > apparent_distance) {
    apparent_ = p;
    apparent_distance = distance;
  }
  const double r = adaptive_shaping_ratio(distance, apparent_distance, epsilon_);
  // Slow adaptation: ṗ_a = (p − p_a)/T.
  apparent_ += (timing_.dt / t_adapt_) * (p - apparent_);
  return r;
}

std::vector<ChannelInfo> AdaptiveShaping::channels() const {
  std::vector<ChannelInfo> out = EndpointController::channels();
  out.push_back(ChannelInfo{"apparent_initial", 2, "m", "apparent initial endpoint", {"x", "y"}});
  return out;
}

void AdaptiveShaping::record(StateLog& log, int first_index) const {
  EndpointController::record(log, first_index);
  log.set(first_index + 2, apparent_);
}

}  // namespace skelarm
