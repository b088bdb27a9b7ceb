#pragma once
/// @file Reaching by online reference shaping (Seto & Sugihara 2009, 2010): an endpoint spring
/// whose equilibrium p_s is a second-order lag of r p* + (1 − r) p, integrated once per control
/// step in update(); r fixed, position dependent, or adaptive. Theory: spec/reaching-control.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/control/reaching_controllers.hpp"

namespace skelarm {

/// The fixed-step loop a stateful endpoint controller runs in.
struct ReachingTiming {
  double dt{0.002};  ///< control step (s), > 0: the step of the equilibrium integration
  /// Steps of the run (round(duration/dt)). simulate_controlled calls update() steps + 1 times;
  /// as the reference implementation, the last call (the final frame after the last step) does
  /// not advance the state. Negative: every call advances it.
  long steps{-1};
  bool operator==(const ReachingTiming&) const = default;
};

/// Gains of `online_shaping`.
struct OnlineShapingSettings {
  double k_task{150.0};  ///< task-space stiffness (N/m), >= 0
  double d_task{25.0};   ///< task-space damping (N·s/m), >= 0
  double c_joint{0.0};   ///< joint damping (N·m·s/rad), >= 0
  double r{0.5};         ///< fixed shaping ratio, 0 < r <= 1
  double t1{0.2};        ///< first lag time constant (s), > 0
  double t2{0.2};        ///< second lag time constant (s), > 0
  bool operator==(const OnlineShapingSettings&) const = default;
};

/// Gains of `position_dependent_shaping`: r(d) = ½(√((d − 1)² + 4a) − (d − 1)).
struct PositionDependentShapingSettings {
  double k_task{150.0};  ///< task-space stiffness (N/m), >= 0
  double d_task{25.0};   ///< task-space damping (N·s/m), >= 0
  double c_joint{0.0};   ///< joint damping (N·m·s/rad), >= 0
  double a{0.01};        ///< schedule parameter, > 0 (r(1) = √a)
  double t1{0.2};        ///< first lag time constant (s), > 0
  double t2{0.2};        ///< second lag time constant (s), > 0
  bool operator==(const PositionDependentShapingSettings&) const = default;
};

/// Gains of `adaptive_shaping`: r = 1 − (1 − ε)|p* − p|/|p* − p_a| with the apparent initial
/// endpoint p_a reset to p when displaced (rapid) and drifting to p with time constant t_adapt.
struct AdaptiveShapingSettings {
  double k_task{150.0};  ///< task-space stiffness (N/m), >= 0
  double d_task{25.0};   ///< task-space damping (N·s/m), >= 0
  double c_joint{0.0};   ///< joint damping (N·m·s/rad), >= 0
  double epsilon{0.01};  ///< smallest ratio, 0 < ε < 1
  double t_adapt{5.0};   ///< slow-adaptation time constant T (s), > 0
  double t1{0.2};        ///< first lag time constant (s), > 0
  double t2{0.2};        ///< second lag time constant (s), > 0
  bool operator==(const AdaptiveShapingSettings&) const = default;
};

/// r(d) = ½(√((d − 1)² + 4a) − (d − 1)) clamped to [0, 1]; d = |p* − p| / |p* − p_0|.
double shaping_ratio(double d, double a);
/// r = 1 − (1 − ε) distance/apparent_distance clamped to [ε, 1]; 1 when apparent_distance is
/// below 1e-12 m (the apparent start is already at the target).
double adaptive_shaping_ratio(double distance, double apparent_distance, double epsilon);

/// Spring-damper to the shaped equilibrium p_s: u = r p* + (1 − r) p, then two cascaded
/// first-order lags by forward Euler, x1 += Δt/T1 (u − x1), x2 += Δt/T2 (x1 − x2), p_s = x2, both
/// seeded with the endpoint at reset(). The fixed-ratio controller; the others override ratio().
class OnlineShaping : public EndpointController {
 public:
  /// Throws std::invalid_argument for a gain out of range or a non-positive dt.
  OnlineShaping(ArmModel model, const Eigen::Vector2d& target, const OnlineShapingSettings& s,
                const ReachingTiming& timing);
  std::string name() const override { return "OnlineReferenceShaping"; }
  void reset(double t, const RobotState& state) override;
  void update(double t, const RobotState& state) override;

 protected:
  /// The common construction; `type` names the controller in validation messages.
  OnlineShaping(ArmModel model, const Eigen::Vector2d& target, const OnlineShapingSettings& s,
                const ReachingTiming& timing, const char* type);
  /// Shaping ratio r for endpoint p; may update adaptation state (called once per step).
  virtual double ratio(const Eigen::Vector2d& p);
  /// The shaped equilibrium stays continuous: the lags move it to the new target.
  void retarget() override {}
  double stiffness(double) const override { return settings_.k_task; }

  OnlineShapingSettings settings_;  ///< r unused by the subclasses
  ReachingTiming timing_;
  Eigen::Vector2d lag1_{Eigen::Vector2d::Zero()};
  Eigen::Vector2d start_{Eigen::Vector2d::Zero()};  ///< endpoint at reset (or at the retarget)
  Eigen::Vector2d last_endpoint_{Eigen::Vector2d::Zero()};  ///< endpoint of the last update
  long updates_{0};
};

/// Online shaping with the position-dependent ratio r(d) (Seto & Sugihara, Humanoids 2009).
/// A new target restarts d from the endpoint of the last update.
class PositionDependentShaping final : public OnlineShaping {
 public:
  PositionDependentShaping(ArmModel model, const Eigen::Vector2d& target,
                           const PositionDependentShapingSettings& s, const ReachingTiming& timing);
  std::string name() const override { return "PositionDependentShaping"; }

 protected:
  double ratio(const Eigen::Vector2d& p) override;
  void retarget() override { start_ = last_endpoint_; }

 private:
  double a_;
};

/// Online shaping with slow and rapid adaptation of the apparent initial endpoint p_a (Seto &
/// Sugihara, IROS 2010); per step: rapid reset, ratio, then p_a += Δt/T (p − p_a). Logs
/// `apparent_initial` (m) after the common channels.
class AdaptiveShaping final : public OnlineShaping {
 public:
  AdaptiveShaping(ArmModel model, const Eigen::Vector2d& target, const AdaptiveShapingSettings& s,
                  const ReachingTiming& timing);
  std::string name() const override { return "AdaptiveReferenceShaping"; }
  void reset(double t, const RobotState& state) override;
  std::vector<ChannelInfo> channels() const override;
  void record(StateLog& log, int first_index) const override;
  /// Apparent initial endpoint p_a after the last update (m).
  const Eigen::Vector2d& apparent_initial() const { return apparent_; }

 protected:
  double ratio(const Eigen::Vector2d& p) override;

 private:
  double epsilon_;
  double t_adapt_;
  Eigen::Vector2d apparent_{Eigen::Vector2d::Zero()};
};

}  // namespace skelarm
