// Tests of engine/control/reaching_controllers.cpp and reference_shaping.cpp: the torque law at one
// state by hand, the shaped-equilibrium and adaptation dynamics, the ratio helpers, convergence on
// the 2-link arm, retargeting, the logged channels and determinism.

#include "engine/control/reaching_controllers.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/control/reference_shaping.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/sim/simulate.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;

constexpr double kRoundTol = 1e-12;
const Eigen::Vector2d kTarget(0.55, 1.21);  // reach.toml's target

RobotState start_state() {
  return {Eigen::Vector2d(34.4 * M_PI / 180.0, 57.3 * M_PI / 180.0), Eigen::Vector2d::Zero()};
}

// Endpoint and Jacobian of the 2-link default arm (lengths 1.0 and 0.8, base at the origin).
void two_link(const Eigen::Vector2d& q, Eigen::Vector2d& p, Eigen::Matrix2d& jac) {
  const double l1 = 1.0, l2 = 0.8, s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s12 = std::sin(q[0] + q[1]), c12 = std::cos(q[0] + q[1]);
  p << l1 * c1 + l2 * c12, l1 * s1 + l2 * s12;
  jac << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
}

ControlledRun reach(Controller& controller, double duration, const RobotState& from) {
  ControlledOptions options;
  options.duration = duration;
  options.dt = 0.002;
  return simulate_controlled(default_two_link_arm(), from, controller, options);
}

double final_error(const ControlledRun& run, const Eigen::Vector2d& target) {
  const int tip = run.log.index("tip");
  return (run.log.at(tip, run.log.frames() - 1) - target).norm();
}

}  // namespace

TEST_CASE("reaching: the torque law at one state against a hand computation", "[reaching]") {
  const RobotState s{Eigen::Vector2d(0.3, 0.5), Eigen::Vector2d(0.2, -0.1)};
  Eigen::Vector2d p;
  Eigen::Matrix2d jac;
  two_link(s.q, p, jac);
  const Eigen::Vector2d v = jac * s.dq;
  Eigen::VectorXd tau(2);

  VirtualSpringDamper vsd(default_two_link_arm(), kTarget,
                          {.k_task = 120.0, .d_task = 20.0, .c_joint = 2.0});
  vsd.control(0.0, s, tau);
  const Eigen::Vector2d expected =
      jac.transpose() * (120.0 * (kTarget - p) - 20.0 * v) - 2.0 * s.dq;
  REQUIRE((tau - expected).cwiseAbs().maxCoeff() < kRoundTol);
  REQUIRE((vsd.endpoint() - p).cwiseAbs().maxCoeff() < kRoundTol);

  TimeVaryingStiffness tvs(default_two_link_arm(), kTarget,
                           {.k0 = 100.0, .alpha = 4.0, .zeta1 = 0.2, .c_joint = 0.5});
  tvs.reset(0.1, s);  // onset at 0.1 s: the schedule is at t − 0.1 = 0.3 s
  tvs.control(0.4, s, tau);
  const double at = 4.0 * 0.3;
  const double k = 100.0 * (1.0 - (1.0 + at + at * at / 2.0) * std::exp(-at));
  REQUIRE_THAT(time_varying_stiffness(0.3, 100.0, 4.0), WithinAbs(k, kRoundTol));
  const Eigen::Vector2d expected_tvs =
      jac.transpose() * (k * (kTarget - p) - 0.2 * 100.0 * v) - 0.5 * s.dq;
  REQUIRE((tau - expected_tvs).cwiseAbs().maxCoeff() < kRoundTol);
  REQUIRE(time_varying_stiffness(0.0, 100.0, 4.0) == 0.0);
  REQUIRE_THAT(time_varying_stiffness(50.0, 100.0, 4.0), WithinAbs(100.0, 1e-9));
}

TEST_CASE("reaching: the shaped equilibrium is two forward-Euler lags seeded at the endpoint",
          "[reaching]") {
  const RobotState s = start_state();
  const Eigen::Vector2d p0 = endpoint_position(default_two_link_arm(), s.q);
  const double dt = 0.002, t1 = 0.1, t2 = 0.3, r = 0.4;
  OnlineShaping shaper(default_two_link_arm(), kTarget, {.r = r, .t1 = t1, .t2 = t2},
                       {.dt = dt, .steps = 50});
  shaper.reset(0.0, s);
  REQUIRE(shaper.equilibrium() == p0);
  // Arm held still: u = r p* + (1 − r) p0 is constant; iterate the recursion by hand.
  const Eigen::Vector2d u = r * kTarget + (1 - r) * p0;
  Eigen::Vector2d x1 = p0, x2 = p0;
  for (int k = 0; k < 50; ++k) {
    shaper.update(k * dt, s);
    x1 += dt / t1 * (u - x1);
    x2 += dt / t2 * (x1 - x2);
    REQUIRE((shaper.equilibrium() - x2).cwiseAbs().maxCoeff() < kRoundTol);
  }
  // The step-51 call is the final frame: the reference implementation does not advance there.
  shaper.update(50 * dt, s);
  REQUIRE(shaper.equilibrium() == x2);
  // Without a step count every call advances, and the lag converges to u.
  OnlineShaping free_running(default_two_link_arm(), kTarget, {.r = r}, {.dt = dt});
  free_running.reset(0.0, s);
  for (int k = 0; k < 20000; ++k)
    free_running.update(k * dt, s);
  REQUIRE((free_running.equilibrium() - u).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("reaching: shaping-ratio helpers at the ends of their ranges", "[reaching]") {
  REQUIRE_THAT(shaping_ratio(1.0, 0.01), WithinAbs(0.1, kRoundTol));  // √a at the start
  REQUIRE(shaping_ratio(0.0, 0.01) == 1.0);                           // clamped at the target
  REQUIRE(shaping_ratio(2.0, 0.01) < shaping_ratio(1.0, 0.01));       // pushed away: gentler
  REQUIRE_THAT(adaptive_shaping_ratio(0.3, 0.3, 0.01), WithinAbs(0.01, kRoundTol));
  REQUIRE(adaptive_shaping_ratio(0.0, 0.3, 0.01) == 1.0);
  REQUIRE_THAT(adaptive_shaping_ratio(0.15, 0.3, 0.01), WithinAbs(1 - 0.99 * 0.5, kRoundTol));
  REQUIRE(adaptive_shaping_ratio(0.5, 0.3, 0.01) == 0.01);  // clamped below
  REQUIRE(adaptive_shaping_ratio(0.1, 0.0, 0.01) == 1.0);   // guarded denominator
}

TEST_CASE("reaching: slow adaptation drifts p_a to the endpoint, rapid adaptation resets it",
          "[reaching]") {
  const double dt = 0.002, t_adapt = 0.5;
  const RobotState s = start_state();
  const Eigen::Vector2d p0 = endpoint_position(default_two_link_arm(), s.q);
  AdaptiveShaping adaptive(default_two_link_arm(), kTarget, {.t_adapt = t_adapt}, {.dt = dt});
  adaptive.reset(0.0, s);
  // Move the arm a little towards the target (inside the reaching region) and hold it there.
  RobotState moved = s;
  moved.q[1] += 0.05;
  const Eigen::Vector2d p = endpoint_position(default_two_link_arm(), moved.q);
  REQUIRE((kTarget - p).norm() < (kTarget - p0).norm());
  Eigen::Vector2d pa = p0;
  for (int k = 0; k < 100; ++k) {
    adaptive.update(k * dt, moved);
    pa += dt / t_adapt * (p - pa);
    REQUIRE((adaptive.apparent_initial() - pa).cwiseAbs().maxCoeff() < kRoundTol);
  }
  // A displacement beyond the reaching region restarts p_a at the endpoint.
  RobotState pushed = s;
  pushed.q[1] -= 0.4;
  const Eigen::Vector2d far = endpoint_position(default_two_link_arm(), pushed.q);
  REQUIRE((kTarget - far).norm() > (kTarget - adaptive.apparent_initial()).norm());
  adaptive.update(100 * dt, pushed);
  REQUIRE((adaptive.apparent_initial() - far).cwiseAbs().maxCoeff() < kRoundTol);
}

TEST_CASE("reaching: every controller brings the 2-link endpoint to the target", "[reaching]") {
  const double duration = 5.0;
  const ReachingTiming timing{.dt = 0.002, .steps = 2500};
  std::vector<std::unique_ptr<EndpointController>> controllers;
  controllers.push_back(std::make_unique<VirtualSpringDamper>(default_two_link_arm(), kTarget,
                                                              VirtualSpringDamperSettings{}));
  controllers.push_back(std::make_unique<TimeVaryingStiffness>(default_two_link_arm(), kTarget,
                                                               TimeVaryingStiffnessSettings{}));
  controllers.push_back(std::make_unique<OnlineShaping>(default_two_link_arm(), kTarget,
                                                        OnlineShapingSettings{}, timing));
  controllers.push_back(std::make_unique<PositionDependentShaping>(
      default_two_link_arm(), kTarget, PositionDependentShapingSettings{}, timing));
  controllers.push_back(std::make_unique<AdaptiveShaping>(default_two_link_arm(), kTarget,
                                                          AdaptiveShapingSettings{}, timing));
  for (const auto& c : controllers) {
    INFO(c->name());
    const ControlledRun run = reach(*c, duration, start_state());
    REQUIRE(run.status == RunStatus::ok);
    REQUIRE(run.log.frames() == 2501);
    const double start_error =
        (endpoint_position(default_two_link_arm(), start_state().q) - kTarget).norm();
    REQUIRE(start_error > 0.2);
    REQUIRE(final_error(run, kTarget) < 0.02);  // the scenario's tolerance
  }
}

TEST_CASE("reaching: retargeting drives the endpoint to the new target", "[reaching]") {
  const Eigen::Vector2d second(0.9, 0.9);
  for (int kind = 0; kind < 2; ++kind) {
    std::unique_ptr<EndpointController> c;
    if (kind == 0)
      c = std::make_unique<VirtualSpringDamper>(default_two_link_arm(), kTarget,
                                                VirtualSpringDamperSettings{});
    else
      c = std::make_unique<PositionDependentShaping>(default_two_link_arm(), kTarget,
                                                     PositionDependentShapingSettings{},
                                                     ReachingTiming{.dt = 0.002});
    INFO(c->name());
    const ControlledRun first = reach(*c, 5.0, start_state());
    REQUIRE(final_error(first, kTarget) < 0.02);
    const std::size_t last = first.log.frames() - 1;
    const RobotState here{first.log.at(first.log.index("q"), last),
                          first.log.at(first.log.index("dq"), last)};
    const Eigen::Vector2d before = c->equilibrium();
    c->set_target(second);
    REQUIRE(c->target() == second);
    // A fixed equilibrium jumps to the new target; a shaped one stays continuous.
    REQUIRE(c->equilibrium() == (kind == 0 ? second : before));
    // A second run from where the first ended (reset keeps the target: shapers restart at p).
    const ControlledRun then = reach(*c, 5.0, here);
    CAPTURE(final_error(then, second));
    REQUIRE(final_error(then, second) < 0.02);
  }
  VirtualSpringDamper vsd(default_two_link_arm(), kTarget, {});
  REQUIRE_THROWS_WITH(vsd.set_target(Eigen::Vector2d(NAN, 0.0)), Contains("must be finite"));
}

TEST_CASE("reaching: logged channels, names and shapes as the reference implementation",
          "[reaching]") {
  const ReachingTiming timing{.dt = 0.002, .steps = 250};
  TimeVaryingStiffness tvs(default_two_link_arm(), kTarget, {});
  AdaptiveShaping adaptive(default_two_link_arm(), kTarget, {}, timing);
  const ControlledRun a = reach(tvs, 0.5, start_state());
  const ControlledRun b = reach(adaptive, 0.5, start_state());
  REQUIRE(a.log.info(a.log.index("endpoint")).width == 2);
  REQUIRE(a.log.info(a.log.index("equilibrium")).width == 2);
  REQUIRE(a.log.info(a.log.index("stiffness")).width == 0);
  REQUIRE(b.log.info(b.log.index("apparent_initial")).width == 2);
  REQUIRE(a.log.index("endpoint") == 3);  // after q, dq, tau as in the reference logs
  REQUIRE(b.log.index("apparent_initial") == 5);
  REQUIRE(a.log.producer == "TimeVaryingStiffness");
  REQUIRE(b.log.producer == "AdaptiveReferenceShaping");
  // Logged endpoint = the tip; stiffness at frame k = k(t_k); equilibrium = target.
  for (std::size_t k = 0; k < a.log.frames(); k += 50) {
    REQUIRE(a.log.at(a.log.index("endpoint"), k) == a.log.at(a.log.index("tip"), k));
    REQUIRE_THAT(a.log.at(a.log.index("stiffness"), k)[0],
                 WithinAbs(time_varying_stiffness(a.log.time()[k], 150.0, 6.0), kRoundTol));
    REQUIRE(a.log.at(a.log.index("equilibrium"), k) == kTarget);
  }
  // The shaped equilibrium moved at frame 0 already, and not at the final frame.
  const int eq = b.log.index("equilibrium");
  const std::size_t n = b.log.frames();
  REQUIRE(b.log.at(eq, 0) != b.log.at(b.log.index("tip"), 0));
  REQUIRE(b.log.at(eq, n - 1) == b.log.at(eq, n - 2));
  REQUIRE(b.log.at(eq, n - 2) != b.log.at(eq, n - 3));
}

TEST_CASE("reaching: runs are deterministic", "[reaching]") {
  AdaptiveShaping first(default_two_link_arm(), kTarget, {}, {.dt = 0.002, .steps = 500});
  AdaptiveShaping second(default_two_link_arm(), kTarget, {}, {.dt = 0.002, .steps = 500});
  const ControlledRun a = reach(first, 1.0, start_state());
  const ControlledRun b = reach(second, 1.0, start_state());
  const ControlledRun again = reach(first, 1.0, start_state());  // reset restores the state
  REQUIRE(a.log == b.log);
  REQUIRE(a.log == again.log);
}

TEST_CASE("reaching: settings out of range are refused naming the key", "[reaching]") {
  const ArmModel arm = default_two_link_arm();
  REQUIRE_THROWS_WITH(VirtualSpringDamper(arm, kTarget, {.k_task = -1.0}),
                      Contains("virtual_spring_damper: k_task must be finite and >= 0, got -1"));
  REQUIRE_THROWS_WITH(TimeVaryingStiffness(arm, kTarget, {.zeta1 = NAN}), Contains("zeta1"));
  REQUIRE_THROWS_WITH(OnlineShaping(arm, kTarget, {.r = 0.0}, {}), Contains("r must be in (0, 1]"));
  REQUIRE_THROWS_WITH(OnlineShaping(arm, kTarget, {.t1 = 0.0}, {}), Contains("t1 must be"));
  REQUIRE_THROWS_WITH(OnlineShaping(arm, kTarget, {}, {.dt = 0.0}), Contains("dt must be"));
  REQUIRE_THROWS_WITH(PositionDependentShaping(arm, kTarget, {.a = 0.0}, {}),
                      Contains("position_dependent_shaping: a must be finite and > 0"));
  REQUIRE_THROWS_WITH(AdaptiveShaping(arm, kTarget, {.epsilon = 1.0}, {}),
                      Contains("epsilon must be in (0, 1)"));
  REQUIRE_THROWS_WITH(AdaptiveShaping(arm, kTarget, {.t_adapt = -2.0}, {}), Contains("t_adapt"));
  REQUIRE_THROWS_WITH(VirtualSpringDamper(arm, Eigen::Vector2d(INFINITY, 0), {}),
                      Contains("target must be finite"));
}

}  // namespace skelarm

namespace skelarm {
namespace {

// The 4-DoF arm of reference/reaching/reach4__*.toml (lengths, masses, inertias, COMs, limits °).
ArmModel reference_four_link_arm() {
  const double table[4][6] = {{0.1, 0.5, 0.005, 0.05, -20, 30},
                              {0.25, 1.0, 0.01, 0.1, 0, 120},
                              {0.25, 1.0, 0.007, 0.1, 0, 150},
                              {0.15, 0.5, 0.003, 0.05, -20, 90}};
  std::vector<Link> links;
  for (const auto& r : table)
    links.push_back(Link{.length = r[0],
                         .mass = r[1],
                         .inertia = r[2],
                         .com = Eigen::Vector2d(r[3], 0.0),
                         .q_min = r[4] * M_PI / 180.0,
                         .q_max = r[5] * M_PI / 180.0});
  return ArmModel(0.05, links);
}

// Values of the reference logs (reference/reaching/NAME.sklog.npz) at the middle frame and the
// last frame; the whole logs agree to 2e-12 (issue13-findings.md). The io-level test of every
// frame and channel comes with the scenario wiring.
struct LoggedFrames {
  const char* name;
  std::vector<double> tau_mid, equilibrium_mid, q_end;
};

void require_matches(Controller& c, const ArmModel& arm, const RobotState& start, double duration,
                     const LoggedFrames& ref) {
  INFO(ref.name);
  ControlledOptions options;
  options.duration = duration;
  options.dt = 0.002;
  const ControlledRun run = simulate_controlled(arm, start, c, options);
  const std::size_t last = run.log.frames() - 1, mid = last / 2;
  REQUIRE(last == static_cast<std::size_t>(std::lround(duration / 0.002)));
  auto near = [](const Eigen::VectorXd& got, const std::vector<double>& want) {
    for (std::size_t j = 0; j < want.size(); ++j)
      REQUIRE_THAT(got[Eigen::Index(j)], WithinAbs(want[j], 1e-9));
  };
  near(run.log.at(run.log.index("tau"), mid), ref.tau_mid);
  near(run.log.at(run.log.index("equilibrium"), mid), ref.equilibrium_mid);
  near(run.log.at(run.log.index("q"), last), ref.q_end);
}

}  // namespace

TEST_CASE("reaching: the reference implementation's runs, sampled frames to 1e-9", "[reaching]") {
  const ArmModel arm4 = reference_four_link_arm();
  const RobotState start4{Eigen::Vector4d::Constant(15.0 * M_PI / 180.0), Eigen::Vector4d::Zero()};
  const Eigen::Vector2d target4(0.0, 0.4);
  const ReachingTiming timing{.dt = 0.002, .steps = 2500};
  VirtualSpringDamper vsd(arm4, target4, {});
  require_matches(
      vsd, arm4, start4, 5.0,
      {"reach4__virtual_spring_damper",
       {0.01049084043268023, 0.0081460499535442599, 0.0018580988479914378, -2.9855329160101808e-05},
       {0, 0.40000000000000002},
       {0.46714571749791839, 0.17124763379875155, 2.0441220852353408, -0.2284325114948226}});
  TimeVaryingStiffness tvs(arm4, target4, {});
  require_matches(
      tvs, arm4, start4, 5.0,
      {"reach4__time_varying_stiffness",
       {-0.82682192753982875, -0.91011422047684654, -0.98122764273540497, -0.38719036107815685},
       {0, 0.40000000000000002},
       {0.27237492867644947, 0.42800431594507532, 1.812439236128526, 0.18126082013073039}});
  OnlineShaping online(arm4, target4, {}, timing);
  require_matches(
      online, arm4, start4, 5.0,
      {"reach4__online_shaping",
       {0.028646707079672803, 0.017443860795552366, -0.012766115386456868, -0.001211160193672952},
       {0.041146651065927124, 0.40386637364373018},
       {0.45545466573605681, 0.17615015740185466, 2.0379090459557205, -0.2104498057623706}});
  PositionDependentShaping position(arm4, target4, {}, timing);
  require_matches(
      position, arm4, start4, 5.0,
      {"reach4__position_dependent_shaping",
       {-0.045568693885112109, -0.041425506952673476, -0.025115448736733631,
        -0.0023423160756670886},
       {0.10058505071217499, 0.40918578474059042},
       {0.49004933504481807, 0.12620271171377825, 1.9683283536098846, 0.027974577209820387}});
  AdaptiveShaping adaptive(arm4, target4, {}, timing);
  require_matches(
      adaptive, arm4, start4, 5.0,
      {"reach4__adaptive_shaping",
       {0.05303353102752574, 0.045281093864032201, 0.023941707545594861, 0.0030564452891792102},
       {0.48148545320733888, 0.44519371936900404},
       {0.43019129750095231, 0.21318263446694569, 1.6534196144181355, 0.68353989352405753}});
  VirtualSpringDamper vsd2(default_two_link_arm(), kTarget,
                           {.k_task = 120.0, .d_task = 20.0, .c_joint = 2.0});
  require_matches(vsd2, default_two_link_arm(), start_state(), 2.0,
                  {"reach2__virtual_spring_damper__c_joint-2",
                   {0.017390610494756879, -0.010768466133930534},
                   {0.55000000000000004, 1.21},
                   {0.50066421531160177, 1.4915673128427565}});
  TimeVaryingStiffness tvs2(default_two_link_arm(), kTarget,
                            {.k0 = 100.0, .alpha = 4.0, .zeta1 = 0.2});
  require_matches(tvs2, default_two_link_arm(), start_state(), 2.0,
                  {"reach2__time_varying_stiffness__k0-100",
                   {0.093993348738040272, -0.14349064607961151},
                   {0.55000000000000004, 1.21},
                   {0.50065951096961181, 1.491073303272314}});
}

}  // namespace skelarm
