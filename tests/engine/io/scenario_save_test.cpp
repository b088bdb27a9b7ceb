// Tests of engine/io/scenario_save.cpp: the saved text, load(save(s)) == s for every example and
// for hand-built scenarios covering every field, exact doubles, and the atomic file write.

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/io/scenario_file.hpp"
#include "engine/io/work_limits.hpp"
#include "scenario_test_support.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using skelarm::ControllerType;
using skelarm::CurveType;
using skelarm::LinkSpec;
using skelarm::Scenario;
using skelarm::TargetSpec;
using skelarm::TaskType;
using skelarm::ThresholdSpec;
using skelarm::io::parse_scenario;
using skelarm::io::save_scenario;

/// load(save(s)) == s, and saving again gives the same text.
void check_round_trip(const Scenario& s) {
  const std::string text = save_scenario(s);
  INFO(text);
  const Scenario back = parse_scenario(text, s.name + ".toml");
  CHECK(back == s);
  CHECK(save_scenario(back) == text);
}

LinkSpec link(double length, double mass, double inertia, Eigen::Vector2d com, double lo, double hi,
              std::optional<double> q0 = std::nullopt) {
  LinkSpec l;
  l.length = length;
  l.mass = mass;
  l.inertia = inertia;
  l.com = com;
  l.limit_min_deg = lo;
  l.limit_max_deg = hi;
  l.q0_deg = q0;
  return l;
}

/// A resolved reaching scenario with a non-default value in every field it reads.
Scenario hand_built() {
  Scenario s;
  s.name = "hand";
  s.skeleton.base_length = 0.25;
  s.skeleton.links = {link(1.5, 2.0, 0.3, {0.7, -0.01}, -170.0, 95.5, 12.5),
                      link(0.8, 0.0, 0.0, {0.4, 0.0}, -180.0, 180.0)};
  s.initial.q_deg = {10.1, -20.2};
  s.initial.dq_deg = {1.5, 0.0};
  s.task = {
      .duration = 1.75,
      .settings = skelarm::ReachingTaskSpec{
          .target = TargetSpec{{0.55, 1.21}, "goal \"A\"\n\t\\ \xc3\xbc \x7f", "#ff00ff", 0.015},
          .schedule = skelarm::Schedule::cubic,
          .to_joints = {.method = skelarm::IkConversion{skelarm::IkMethod::sr_inverse},
                        .reference_dt = 0.01}}};
  s.simulator = {0.001, false, {0.0, -9.81}};
  s.controller = {
      .settings = skelarm::InverseDynamicsPdSettings{.kp = {150.0, 120.0}, .kd = {25.0}},
      .model_error = {.mass_scale = 1.1, .inertia_scale = 0.9}};
  s.disturbances = {{0.5, 0.7, {1.0, -2.0}}, {0.6, 0.6, {0.0, 3.25}}};
  s.render = {800, 600, 24.5, false, true, false, 0};
  s.report.thresholds = {{"endpoint.final_error", 0.002, std::nullopt},
                         {"endpoint.reached", 0.0, true},
                         {"run.diverged", 0.0, false},
                         {"torque.rms", 12.5, std::nullopt}};
  return s;
}

/// `s` with its task replaced by `settings` (and the default duration).
Scenario with_task_settings(Scenario s, skelarm::TaskFileSettings settings) {
  s.task = skelarm::TaskSpec{.settings = std::move(settings)};
  return s;
}

/// The reaching task of hand_built().
skelarm::ReachingTaskSpec& reaching(Scenario& s) {
  return std::get<skelarm::ReachingTaskSpec>(s.task.settings);
}

/// The gains of a PD-type controller.
std::vector<double>& kp_of(Scenario& s) {
  return std::visit(
      [](auto& c) -> std::vector<double>& {
        if constexpr (requires { c.kp; })
          return c.kp;
        else
          throw std::logic_error("not a PD-type controller");
      },
      s.controller.settings);
}

double random_finite(std::mt19937_64& rng) {
  while (true) {
    const double v = std::bit_cast<double>(rng());
    if (std::isfinite(v)) return v;
  }
}

double random_positive(std::mt19937_64& rng) {
  while (true) {
    const double v = std::abs(random_finite(rng));
    if (v > 0) return v;
  }
}

}  // namespace

TEST_CASE("save_scenario writes every key, [skeleton] layout, exact doubles", "[io][scenario]") {
  const Scenario s = parse_scenario(skelarm::test::kMinimal, "minimal.toml");
  CHECK(save_scenario(s) == R"([skeleton]
base_length = 0.0

[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.0, 0.0]
limits = [-180.0, 180.0]

[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
com = [0.0, 0.0]
limits = [-180.0, 180.0]

[initial]
q = [0.0, 0.0]
dq = [0.0, 0.0]

[task]
type = "reaching"
duration = 2.0
schedule = "minimum_jerk"
target = { pos = [0.5, 1.0], label = "", color = "purple" }
conversion = "ik"
ik_method = "lm_sugihara"
reference_dt = 0.02

[simulator]
dt = 0.002
enforce_limits = true
gravity = [0.0, 0.0]

[controller]
type = "computed_torque"
kp = 200.0
kd = 30.0

[controller.model_error]
mass_scale = 1.0
inertia_scale = 1.0

[render]
size = [640, 480]
fps = 30.0
frames = true
show_com = false
trail = true
ghosts = 5

[report.thresholds]
)");
}

TEST_CASE("round trip: every example", "[io][scenario]") {
  std::vector<fs::path> files;
  for (const fs::path& dir :
       {skelarm::test::reference_path("examples"), fs::path(SKELARM_SOURCE_DIR) / "scenarios"}) {
    if (!fs::is_directory(dir)) {
      SKELARM_SKIP("example folder " << dir.string() << " not found");
      continue;
    }
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  int loaded = 0;
  for (const fs::path& file : files) {
    INFO(file.string());
    Scenario s;
    try {
      s = parse_scenario(skelarm::test::read_text(file), file.filename().string());
    } catch (const skelarm::io::InputError&) {
      continue;  // robot files and the endpoint-controller example (see scenario_file_test)
    }
    ++loaded;
    check_round_trip(s);
  }
  CHECK(loaded >= 4);
}

TEST_CASE("round trip: hand-built scenarios covering every field", "[io][scenario]") {
  const Scenario base = hand_built();
  SECTION("reaching with every target field, gains per joint, model error, disturbances") {
    check_round_trip(base);
  }
  SECTION("reaching with a position-only target and no thresholds or disturbances") {
    Scenario s = base;
    reaching(s).target = TargetSpec{{-0.3, 0.2}, "", "purple", std::nullopt};
    s.disturbances.clear();
    s.report.thresholds.clear();
    check_round_trip(s);
  }
  SECTION("multi-target reaching") {
    const Scenario s =
        with_task_settings(base, skelarm::MultiTargetReachingTaskSpec{
                                     .targets = {TargetSpec{{1.2, 0.4}, "A", "purple", 0.03},
                                                 TargetSpec{{0.3, 1.2}, "B", "teal", std::nullopt},
                                                 TargetSpec{{-0.4, 0.9}, "", "orange", 1e-3}},
                                     .active = 2,
                                     .schedule = skelarm::Schedule::linear});
    check_round_trip(s);
  }
  SECTION("every periodic curve, with IK and with resolved-rate conversion") {
    for (CurveType type : {CurveType::circle, CurveType::ellipse, CurveType::lemniscate,
                           CurveType::vertical_lemniscate, CurveType::rose}) {
      INFO(skelarm::to_string(type));
      Scenario s = with_task_settings(base, skelarm::PeriodicCurveTask{});
      s.task.duration = 6.0;
      skelarm::PeriodicCurveTask& task = std::get<skelarm::PeriodicCurveTask>(s.task.settings);
      skelarm::CurveParams& curve = task.curve;
      curve = skelarm::default_curve_params(type);
      curve.center = {0.9, -0.1};
      curve.period = 3.0;
      switch (type) {
        case CurveType::circle:
          curve.radius = 0.15;
          curve.phase = 0.5;
          break;
        case CurveType::ellipse:
          curve.a = 0.4;
          curve.b = 0.25;
          curve.phase = -1.25;
          break;
        case CurveType::lemniscate:
          curve.a = 0.3;
          break;
        case CurveType::vertical_lemniscate:
          curve.a = 0.2;
          curve.b = 0.35;
          break;
        case CurveType::rose:
          curve.a = 0.2;
          curve.k = 5.0;
          break;
      }
      task.to_joints.method = skelarm::IkConversion{skelarm::IkMethod::pseudoinverse};
      check_round_trip(s);
      task.to_joints.method =
          skelarm::IkConversion{.ik_method = skelarm::IkMethod::lm,
                                .interpolation = skelarm::ReferenceInterpolation::cubic};
      CHECK(save_scenario(s).find("\nreference_interpolation = \"cubic\"\n") != std::string::npos);
      check_round_trip(s);
      task.to_joints.method = skelarm::ResolvedRateConversion{.damping = 2e-3, .k_task = 10.0};
      task.to_joints.reference_dt = 0.002;
      check_round_trip(s);
    }
  }
  SECTION("trajectory tracking and joint trajectory tracking") {
    Scenario s = with_task_settings(
        base, skelarm::TrajectoryTrackingTaskSpec{
                  .file = "data/rec \"1\".sklog.npz",
                  .interpolator = skelarm::Interpolator::linear,
                  .to_joints = {.method = skelarm::IkConversion{skelarm::IkMethod::nr}}});
    check_round_trip(s);
    s = with_task_settings(
        base, skelarm::JointTrajectoryTrackingTaskSpec{.file = "/abs/path/rec.sklog.npz"});
    s.task.duration = 3.0;
    check_round_trip(s);
  }
  SECTION("joint reaching") {
    const Scenario s = with_task_settings(
        base, skelarm::JointReachingTaskSpec{.q_target_deg = {100.0, -45.5},
                                             .schedule = skelarm::Schedule::quintic});
    check_round_trip(s);
  }
  SECTION("every controller type") {
    Scenario s = base;
    s.controller = {.settings = skelarm::MpcSettings{.horizon = 9,
                                                     .q_weight = {10.0, 20.0},
                                                     .dq_weight = {0.5},
                                                     .tau_weight = 2e-3,
                                                     .terminal_weight = {40.0, 60.0},
                                                     .tau_max = {30.0, 12.5},
                                                     .limit_weight = 1e4,
                                                     .max_iter = 7,
                                                     .hard_limits = true,
                                                     .endpoint_weight = 3.0},
                    .model_error = {.mass_scale = 0.8}};
    check_round_trip(s);
    auto& mpc = std::get<skelarm::MpcSettings>(s.controller.settings);
    mpc.tau_max = {15.0};
    check_round_trip(s);
    mpc.tau_max.clear();
    check_round_trip(s);
    s.controller = {.settings = skelarm::ComputedTorqueSettings{.kp = {7.0}, .kd = {0.0, 2.0}},
                    .model_error = {}};
    check_round_trip(s);
    s.controller = {.settings = skelarm::JointPdSettings{.kp = {7.0}, .kd = {0.0, 2.0}},
                    .model_error = {}};
    check_round_trip(s);
  }
  SECTION("each endpoint (reaching) controller, defaults and non-default gains") {
    Scenario s = base;  // a reaching task: the endpoint controllers need its target
    const std::vector<skelarm::ControllerSettings> endpoint = {
        skelarm::VirtualSpringDamperSettings{},
        skelarm::VirtualSpringDamperSettings{.k_task = 90.5, .d_task = 0.0, .c_joint = 2.0},
        skelarm::TimeVaryingStiffnessSettings{},
        skelarm::TimeVaryingStiffnessSettings{
            .k0 = 100.0, .alpha = 4.0, .zeta1 = 0.2, .c_joint = 0.1},
        skelarm::OnlineShapingSettings{},
        skelarm::OnlineShapingSettings{
            .k_task = 80.0, .d_task = 12.0, .c_joint = 0.3, .r = 1.0, .t1 = 0.05, .t2 = 0.3},
        skelarm::PositionDependentShapingSettings{},
        skelarm::PositionDependentShapingSettings{
            .k_task = 70.0, .d_task = 11.0, .c_joint = 0.0, .a = 1e-3, .t1 = 0.1, .t2 = 0.4},
        skelarm::AdaptiveShapingSettings{},
        skelarm::AdaptiveShapingSettings{.k_task = 60.0,
                                         .d_task = 10.0,
                                         .c_joint = 0.5,
                                         .epsilon = 0.05,
                                         .t_adapt = 2.5,
                                         .t1 = 0.15,
                                         .t2 = 0.25}};
    for (const skelarm::ControllerSettings& c : endpoint) {
      s.controller = {.settings = c, .model_error = {.inertia_scale = 1.25}};
      INFO(skelarm::to_string(s.controller.type()));
      check_round_trip(s);
    }
  }
  SECTION("one link and four links") {
    Scenario one = base;
    one.skeleton.links.resize(1);
    one.initial = {{-5.0}, {2.0}};
    kp_of(one) = {10.0};
    check_round_trip(one);
    Scenario four = base;
    four.skeleton.links = {link(0.1, 0.5, 0.005, {0.05, 0.0}, -20.0, 30.0),
                           link(0.25, 1.0, 0.01, {0.1, 0.0}, 0.0, 120.0, 0.0),
                           link(0.25, 1.0, 0.007, {0.1, 0.0}, 0.0, 150.0),
                           link(0.15, 0.5, 0.003, {0.05, 0.0}, -20.0, 90.0, -3.0)};
    four.initial = {{15.0, 15.0, 15.0, 15.0}, {0.0, 0.0, 0.0, 0.0}};
    kp_of(four) = {1.0, 2.0, 3.0, 4.0};
    check_round_trip(four);
  }
  SECTION("an unresolved initial state is saved resolved") {
    Scenario s = base;
    s.initial = {};
    const Scenario back = parse_scenario(save_scenario(s), "hand.toml");
    CHECK(back.initial.q_deg == std::vector<double>{12.5, 0.0});
    CHECK(back.initial.dq_deg == std::vector<double>{0.0, 0.0});
  }
}

TEST_CASE("round trip: doubles come back bit for bit", "[io][scenario]") {
  // Random durations, steps and frame rates plan any amount of work: no work limits here.
  constexpr double kNoCap = std::numeric_limits<double>::infinity();
  skelarm::io::set_work_limits({.max_steps = kNoCap, .max_frames = kNoCap, .max_log_gib = kNoCap});
  struct RestoreLimits {
    ~RestoreLimits() { skelarm::io::set_work_limits({}); }
  } restore;
  std::mt19937_64 rng(20240611);
  for (int trial = 0; trial < 200; ++trial) {
    Scenario s = hand_built();
    double lo = random_finite(rng), hi = random_finite(rng);
    if (lo > hi) std::swap(lo, hi);
    s.skeleton.base_length = random_positive(rng);
    s.skeleton.links[0] =
        link(random_positive(rng), random_positive(rng), random_positive(rng),
             {random_finite(rng), random_finite(rng)}, lo, hi, random_finite(rng));
    s.initial = {{random_finite(rng), random_finite(rng)}, {random_finite(rng), -0.0}};
    s.task.duration = random_positive(rng);
    reaching(s).target->pos = {random_finite(rng), random_finite(rng)};
    reaching(s).target->tolerance = random_positive(rng);
    // The loader requires at least one reference interval: reference_dt <= 2·duration.
    reaching(s).to_joints.reference_dt =
        s.task.duration * std::ldexp(1.0, -static_cast<int>(rng() % 40));
    s.simulator.dt = random_positive(rng);
    s.simulator.gravity = {random_finite(rng), random_finite(rng)};
    auto& gains = std::get<skelarm::InverseDynamicsPdSettings>(s.controller.settings);
    gains.kp = {random_positive(rng), 0.0};
    gains.kd = {random_positive(rng)};
    s.controller.model_error.mass_scale = random_positive(rng);
    double start = random_finite(rng), stop = random_finite(rng);
    if (start > stop) std::swap(start, stop);
    s.disturbances = {{start, stop, {random_finite(rng), random_finite(rng)}}};
    s.render.fps = random_positive(rng);
    s.report.thresholds[0].max = random_finite(rng);
    const std::string text = save_scenario(s);
    INFO(text);
    const Scenario back = parse_scenario(text, "hand.toml");
    CHECK(back == s);
    // == treats -0.0 and 0.0 alike; the text keeps the sign too.
    CHECK(std::signbit(back.initial.dq_deg[1]));
  }
}

TEST_CASE("save_scenario to a file is atomic and names the file on failure", "[io][scenario]") {
  skelarm::test::TempDir dir("scenario-save");
  Scenario s = hand_built();
  s.name = "saved";
  const fs::path file = dir.path() / "saved.toml";
  skelarm::io::save_scenario(s, file);
  CHECK(skelarm::test::read_text(file) == save_scenario(s));
  CHECK(skelarm::io::load_scenario(file) == s);

  kp_of(s) = {1.0};  // overwrite the existing file
  skelarm::io::save_scenario(s, file);
  CHECK(skelarm::io::load_scenario(file) == s);
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    (void)entry;
    ++entries;
  }
  CHECK(entries == 1);  // no temporary file left behind

  const fs::path nowhere = dir.path() / "no" / "such" / "dir" / "x.toml";
  try {
    skelarm::io::save_scenario(s, nowhere);
    FAIL("no error");
  } catch (const fs::filesystem_error& e) {
    CHECK(e.path1() == nowhere);
    CHECK(e.code() == std::errc::no_such_file_or_directory);
  }

  Scenario bad = s;
  reaching(bad).target->label = "\xff";
  CHECK_THROWS_WITH(save_scenario(bad),
                    "save_scenario: task.target.label is not valid UTF-8, which TOML cannot hold");
}
