// The control loop allocates nothing per step: simulate_controlled with each controller, the
// task and joint references it samples (interpolation, forward kinematics of a joint reference),
// the simulate_robot adapter of a controller, and the IK solver with its retries. Allocations per
// step are measured as the difference between two runs that differ only in their number of steps,
// so what a run allocates once (the log, the workspaces) cancels out.

#include <nlopt.h>
#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "allocation_counter.hpp"
#include "engine/control/controller.hpp"
#include "engine/control/controllers.hpp"
#include "engine/control/mpc.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"
#include "engine/plan/fk_reference.hpp"
#include "engine/plan/reference.hpp"
#include "engine/plan/spline.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/simulate.hpp"
#include "support/skip.hpp"

namespace {

using skelarm::nomalloc::AllocationCounter;
using skelarm::nomalloc::keep;

// False, with a warning, where the counting allocator is not active (nothing to measure).
bool can_count() {
  if (skelarm::nomalloc::counting_allocator_active()) return true;
  WARN("counting allocator unavailable (not glibc, or under ASan): nothing to measure");
  return false;
}

skelarm::ArmModel control_arm(int n) {
  std::vector<skelarm::Link> links;
  for (int i = 0; i < n; ++i)
    links.push_back(skelarm::Link{.length = 0.5 - 0.05 * i,
                                  .mass = 1.0 - 0.1 * i,
                                  .inertia = 0.02,
                                  .com = {0.2, 0.0},
                                  .q_min = -2.5,
                                  .q_max = 2.5});
  return skelarm::ArmModel(0.05, std::move(links), Eigen::Vector2d(0.0, -9.81));
}

// A sampled joint reference (read by interpolate) from q0 to q0 + 0.6 rad over 0.5 s.
std::shared_ptr<const skelarm::JointReference> sampled_reference(int n) {
  constexpr int kSamples = 26;
  std::vector<double> times(kSamples);
  Eigen::MatrixXd q(kSamples, n);
  for (int k = 0; k < kSamples; ++k) {
    times[static_cast<std::size_t>(k)] = 0.02 * k;
    const double s = std::sin(0.5 * M_PI * k / (kSamples - 1));
    for (int i = 0; i < n; ++i)
      q(k, i) = 0.1 * (i + 1) + 0.6 * s * s;
  }
  return std::make_shared<skelarm::SampledJointReference>(
      skelarm::SampledJointReference::from_positions(std::move(times), std::move(q)));
}

using ControllerFactory = std::function<std::unique_ptr<skelarm::Controller>()>;

// Allocations of one simulate_controlled run of `steps` steps (the controller built outside).
long run_allocations(const skelarm::ArmModel& arm, const ControllerFactory& make, long steps) {
  std::unique_ptr<skelarm::Controller> controller = make();
  const skelarm::RobotState start{.q = Eigen::VectorXd::Constant(arm.dof(), 0.1),
                                  .dq = Eigen::VectorXd::Zero(arm.dof())};
  skelarm::ControlledOptions options{
      .duration = 0.002 * static_cast<double>(steps), .dt = 0.002, .enforce_limits = true};
  options.disturbances.push_back(
      {.start = 0.01, .stop = 0.05, .force = Eigen::Vector2d(1.0, -0.5)});
  AllocationCounter counter;
  skelarm::ControlledRun run = skelarm::simulate_controlled(arm, start, *controller, options);
  const long allocations = counter.allocations();
  keep(run);
  REQUIRE(run.status == skelarm::RunStatus::ok);
  REQUIRE(run.log.frames() == static_cast<std::size_t>(steps) + 1);
  return allocations;
}

// Allocations per step: (A(300 steps) − A(100 steps)) / 200.
double allocations_per_step(const skelarm::ArmModel& arm, const ControllerFactory& make) {
  const long short_run = run_allocations(arm, make, 100);
  const long long_run = run_allocations(arm, make, 300);
  INFO("100 steps: " << short_run << " allocations, 300 steps: " << long_run);
  return static_cast<double>(long_run - short_run) / 200.0;
}

// The MPC variants: Gauss-Newton solves (plain, with the endpoint term) and NLopt's SLSQP ones
// (hard limits).
enum class MpcVariant { plain, endpoint, hard_limits };

skelarm::MpcOptions mpc_options(int n, MpcVariant variant) {
  skelarm::MpcOptions o = skelarm::default_mpc_options(n, 0.002);
  o.max_iter = 5;
  if (variant == MpcVariant::endpoint) o.endpoint_weight = 10.0;
  if (variant == MpcVariant::hard_limits) o.hard_limits = true;
  return o;
}

}  // namespace

TEST_CASE("simulate_controlled allocates nothing per step with the tracking controllers",
          "[nomalloc][control]") {
  if (!can_count()) return;
  for (int n : {2, 4, 7}) {
    const skelarm::ArmModel arm = control_arm(n);
    const auto reference = sampled_reference(n);
    const Eigen::VectorXd kp = Eigen::VectorXd::Constant(n, 100.0);
    const Eigen::VectorXd kd = Eigen::VectorXd::Constant(n, 20.0);
    const std::pair<const char*, ControllerFactory> controllers[] = {
        {"joint PD", [&] { return std::make_unique<skelarm::JointPD>(reference, kp, kd); }},
        {"ID + PD",
         [&] {
           return std::make_unique<skelarm::InverseDynamicsFeedforwardPD>(arm, reference, kp, kd);
         }},
        {"computed torque",
         [&] { return std::make_unique<skelarm::ComputedTorque>(arm, reference, kp, kd); }},
    };
    for (const auto& [name, make] : controllers) {
      INFO(name << ", n = " << n);
      CHECK(allocations_per_step(arm, make) == 0.0);
    }
  }
}

#ifdef SKELARM_WRAP_NLOPT
// The executable links with --wrap=nlopt_optimize: every NLopt solve passes through here, which
// counts what NLopt allocates inside it (its work arrays), so that the rest of the MPC step can
// be held to zero.
namespace {
long g_nlopt_allocations = 0;
}
extern "C" nlopt_result __real_nlopt_optimize(nlopt_opt opt, double* x, double* opt_f);
extern "C" nlopt_result __wrap_nlopt_optimize(nlopt_opt opt, double* x, double* opt_f) {
  const long before = skelarm::nomalloc::allocations_so_far();
  const nlopt_result r = __real_nlopt_optimize(opt, x, opt_f);
  g_nlopt_allocations += skelarm::nomalloc::allocations_so_far() - before;
  return r;
}
#endif

TEST_CASE("simulate_controlled with MPC allocates nothing per step outside NLopt's solve",
          "[nomalloc][control]") {
#ifndef SKELARM_WRAP_NLOPT
  SKELARM_SKIP("nlopt_optimize is not wrapped in this build (needs GNU-style --wrap)");
  return;
#else
  if (!can_count()) return;
  for (int n : {2, 4}) {
    const skelarm::ArmModel arm = control_arm(n);
    const auto reference = sampled_reference(n);
    // The endpoint term samples the task reference N + 1 times per step: here the forward
    // kinematics of the joint reference.
    const auto task = std::make_shared<skelarm::ForwardKinematicsTaskReference>(arm, reference);
    keep(task->sample(0.0));  // this thread's first sample sizes its scratch
    for (MpcVariant variant : {MpcVariant::plain, MpcVariant::endpoint, MpcVariant::hard_limits}) {
      const skelarm::MpcOptions o = mpc_options(n, variant);
      const ControllerFactory make = [&] {
        return std::make_unique<skelarm::JointSpaceMPC>(arm, reference, o, task);
      };
      const long nlopt_before = g_nlopt_allocations;
      const long short_run = run_allocations(arm, make, 100);
      const long nlopt_short = g_nlopt_allocations - nlopt_before;
      const long long_run = run_allocations(arm, make, 300);
      const long nlopt_long = g_nlopt_allocations - nlopt_before - nlopt_short;
      INFO("n = " << n << ", variant " << static_cast<int>(variant) << ": " << short_run << " / "
                  << long_run << " allocations in 100 / 300 steps, of them NLopt's " << nlopt_short
                  << " / " << nlopt_long);
      // The wrapper sees NLopt's solves; the Gauss-Newton ones do not call NLopt at all.
      if (variant == MpcVariant::hard_limits)
        CHECK(nlopt_long > nlopt_short);
      else
        CHECK(nlopt_long == 0);
      CHECK((long_run - nlopt_long) - (short_run - nlopt_short) == 0);
    }
  }
#endif
}

TEST_CASE("task references sample without allocating", "[nomalloc][reference]") {
  if (!can_count()) return;
  for (int n : {2, 4, 7}) {
    const skelarm::ArmModel arm = control_arm(n);
    const auto joints = sampled_reference(n);
    const skelarm::ForwardKinematicsTaskReference fk(arm, joints);
    const skelarm::SampledTaskReference sampled = skelarm::SampledTaskReference::from_positions(
        {0.0, 0.1, 0.3}, (Eigen::MatrixX2d(3, 2) << 0.3, 0.1, 0.4, 0.2, 0.2, 0.5).finished());
    const skelarm::PointToPointTaskReference line({0.3, 0.1}, {0.1, 0.4}, 0.5,
                                                  skelarm::Schedule::minimum_jerk);
    // reference_interpolation = "cubic": the spline through a converted reference's samples.
    const skelarm::SplineJointReference cubic({0.0, 0.1, 0.2, 0.3, 0.5},
                                              Eigen::MatrixXd::Random(5, n));
    Eigen::VectorXd q(n), dq(n), ddq(n);
    const skelarm::TaskSample before = fk.sample(0.13);  // any first-use set-up happens here
    skelarm::TaskSample s;
    long allocations = -1;
    {
      skelarm::nomalloc::NoMallocScope scope;
      for (int k = 0; k < 200; ++k) {
        const double t = -0.05 + 0.003 * k;
        s = fk.sample(t);
        keep(s);
        s = sampled.sample(t);
        keep(s);
        s = line.sample(t);
        keep(s);
        joints->sample(t, q, dq, ddq);
        keep(q);
        cubic.sample(t, q, dq, ddq);
        keep(q);
      }
      s = fk.sample(0.13);
      allocations = scope.allocations();
    }
    INFO("n = " << n);
    CHECK(allocations == 0);
    // Still the same answer after the loop (no state carried between calls).
    CHECK(s.p == before.p);
    CHECK(s.dp == before.dp);
    CHECK(s.ddp == before.ddp);
  }
}

TEST_CASE("a controller's simulate_robot adapter allocates nothing per call",
          "[nomalloc][control]") {
  if (!can_count()) return;
  const skelarm::ArmModel arm = control_arm(3);
  skelarm::ComputedTorque ct(arm, sampled_reference(3), Eigen::VectorXd::Constant(3, 100.0),
                             Eigen::VectorXd::Constant(3, 20.0));
  const skelarm::TorqueIntoFunction torque = skelarm::as_torque_function(ct, 3);
  const skelarm::RobotState state{.q = Eigen::VectorXd::Constant(3, 0.2),
                                  .dq = Eigen::VectorXd::Constant(3, -0.1)};
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(3);
  long allocations = -1;
  {
    skelarm::nomalloc::NoMallocScope scope;
    for (int k = 0; k < 100; ++k)
      torque(0.002 * k, state, tau);
    keep(tau);
    allocations = scope.allocations();
  }
  CHECK(allocations == 0);
  Eigen::VectorXd direct = Eigen::VectorXd::Zero(3);
  ct.control(0.002 * 99, state, direct);
  CHECK(tau == direct);
}

TEST_CASE("IK allocates nothing, retries included", "[nomalloc][ik]") {
  if (!can_count()) return;
  // Two links of 1 m and 0.8 m with ±180° joints: from (−3, −3) rad toward (−1, −1) m the
  // first attempt stops at the elbow's limit and the wrapped seed succeeds.
  const skelarm::ArmModel arm(0.0, {skelarm::Link{.length = 1.0}, skelarm::Link{.length = 0.8}});
  skelarm::IkSolver solver(arm);
  const Eigen::Vector2d target(-1.0, -1.0), q0(-3.0, -3.0);
  int attempts = 0;
  long allocations = -1;
  {
    skelarm::nomalloc::NoMallocScope scope;
    attempts = solver.solve(target, q0).attempts;
    solver.solve(Eigen::Vector2d(0.9, 0.7), q0);
    allocations = scope.allocations();
  }
  CHECK(attempts >= 2);
  CHECK(allocations == 0);
}
