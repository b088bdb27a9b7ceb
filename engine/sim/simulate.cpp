#include "engine/sim/simulate.hpp"
#include "engine/base/text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/model/kinematics.hpp"

namespace skelarm {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::ok:
      return "ok";
    case RunStatus::diverged:
      return "diverged";
  }
  return "?";
}

Eigen::Vector2d disturbance_force(const std::vector<Disturbance>& disturbances, double t) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  for (const Disturbance& d : disturbances)
    if (t >= d.start && t < d.stop) f += d.force;
  return f;
}

namespace {

void validate(const ArmModel& plant, const RobotState& initial, const ControlledOptions& o) {
  check_size("initial q", initial.q.size(), plant.dof());
  check_size("initial dq", initial.dq.size(), plant.dof());
  if (!(o.duration > 0) || !std::isfinite(o.duration))
    throw std::invalid_argument("simulate_controlled: duration must be > 0, got " +
                                format_number(o.duration));
  if (!(o.dt > 0) || !std::isfinite(o.dt))
    throw std::invalid_argument("simulate_controlled: dt must be > 0, got " + format_number(o.dt));
  if (!initial.q.allFinite() || !initial.dq.allFinite())
    throw std::invalid_argument("simulate_controlled: the initial state is not finite");
  for (const Disturbance& d : o.disturbances)
    if (!(d.start <= d.stop) || !d.force.allFinite())
      throw std::invalid_argument(
          "simulate_controlled: a disturbance needs start <= stop and a "
          "finite force, got start " +
          format_number(d.start) + ", stop " + format_number(d.stop));
}

// Indices of the log channels of a controlled run (-1 for those it does not have).
struct RunChannels {
  int q{-1}, dq{-1}, tau{-1};
  int controller{-1};  ///< the first of the controller's channels
  int tip{-1}, f_ext{-1};
};

// q, dq, tau, the controller's channels, tip and (with disturbances) f_ext, in that order.
RunChannels add_run_channels(StateLog& log, int n, const Controller& controller, bool disturbed) {
  RunChannels ch;
  auto joints = [&](const char* name, const char* unit, const char* label) {
    return log.add_channel(ChannelInfo{
        .name = name, .width = n, .unit = unit, .label = label, .columns = joint_columns(n)});
  };
  auto planar = [&](const char* name, const char* unit, const char* label) {
    return log.add_channel(
        ChannelInfo{.name = name, .width = 2, .unit = unit, .label = label, .columns = {"x", "y"}});
  };
  ch.q = joints("q", "rad", "joint angle");
  ch.dq = joints("dq", "rad/s", "joint velocity");
  ch.tau = joints("tau", "N*m", "joint torque");
  for (ChannelInfo& c : controller.channels()) {
    const int i = log.add_channel(std::move(c));
    if (ch.controller < 0) ch.controller = i;
  }
  ch.tip = planar("tip", "m", "endpoint position");
  if (disturbed) ch.f_ext = planar("f_ext", "N", "external endpoint force");
  return ch;
}

}  // namespace

ControlledRun simulate_controlled(const ArmModel& plant, const RobotState& initial,
                                  Controller& controller, const ControlledOptions& options) {
  validate(plant, initial, options);
  const int n = plant.dof();
  const long steps = std::lround(options.duration / options.dt);
  const bool disturbed = !options.disturbances.empty();

  ControlledRun run;
  StateLog& log = run.log;
  const RunChannels ch = add_run_channels(log, n, controller, disturbed);
  log.reserve(static_cast<std::size_t>(steps) + 1);
  log.arm = plant;
  log.producer = controller.name();

  StepWorkspace ws(plant);
  RobotState state = initial;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  PointForce push = endpoint_force(plant, Eigen::Vector2d::Zero());
  double t = 0.0;

  auto diverge = [&](const std::string& why) {
    run.status = RunStatus::diverged;
    run.diverged_at = t;
    run.reason = why;
  };
  // One frame: update → control → record, all but the tip (see record_tip). Returns false when
  // the torque is not finite.
  auto frame = [&]() {
    controller.update(t, state);
    controller.control(t, state, tau);
    log.begin_frame(t);
    log.set(ch.q, state.q);
    log.set(ch.dq, state.dq);
    log.set(ch.tau, tau);
    if (ch.controller >= 0) controller.record(log, ch.controller);
    if (disturbed) {
      push.force = disturbance_force(options.disturbances, t);
      log.set(ch.f_ext, push.force);
    }
    return tau.allFinite();
  };

  controller.reset(t, state);
  // Every 1 % of the run, and at least every 1000 steps: the callback is also how a caller stops
  // a long run (a signal), which must take well under a second even for slow controllers.
  const long progress_every = std::clamp(steps / 100, 1L, 1000L);
  for (long k = 0; k < steps; ++k) {
    if (options.progress && k % progress_every == 0) options.progress(k, steps);
    if (!frame()) {
      log.set(ch.tip, endpoint_position(plant, state.q));
      diverge("non-finite torque from " + controller.name());
      return run;
    }
    const std::span<const PointForce> external(&push, disturbed ? 1 : 0);
    const bool stepped =
        semi_implicit_euler_step(plant, ws, state, tau, options.dt, false, external);
    // The step's forward dynamics ran the plant's kinematics at the q this frame recorded (before
    // q moved), even when the mass matrix then proved singular: its endpoint is the frame's tip,
    // bit for bit what endpoint_position gives, without a third kinematic pass per step.
    log.set(ch.tip, ws.dyn.kin.endpoint());
    if (!stepped) {
      diverge("singular mass matrix");
      return run;
    }
    if (options.enforce_limits && apply_joint_stops(plant, state) > 0) ++run.limit_contacts;
    t += options.dt;
    if (!state.q.allFinite() || !state.dq.allFinite()) {
      diverge("non-finite joint state");
      return run;
    }
  }
  const bool finite = frame();
  log.set(ch.tip, endpoint_position(plant, state.q));
  if (!finite) diverge("non-finite torque from " + controller.name());
  if (options.progress) options.progress(steps, steps);
  return run;
}

}  // namespace skelarm
