// Tests of engine/io/scenario_save.cpp: the saved text, load(save(s)) == s for every example and
// for hand-built scenarios covering every field, exact doubles, and the atomic file write.

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "engine/io/scenario_file.hpp"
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
  s.task.type = TaskType::reaching;
  s.task.duration = 1.75;
  s.task.schedule = skelarm::Schedule::cubic;
  s.task.target = TargetSpec{{0.55, 1.21}, "goal \"A\"\n\t\\ \xc3\xbc \x7f", "#ff00ff", 0.015};
  s.task.ik_method = skelarm::IkMethod::sr_inverse;
  s.task.reference_dt = 0.01;
  s.simulator = {0.001, false, {0.0, -9.81}};
  s.controller.type = ControllerType::inverse_dynamics_pd;
  s.controller.kp = {150.0, 120.0};
  s.controller.kd = {25.0};
  s.controller.mass_scale = 1.1;
  s.controller.inertia_scale = 0.9;
  s.disturbances = {{0.5, 0.7, {1.0, -2.0}}, {0.6, 0.6, {0.0, 3.25}}};
  s.render = {800, 600, 24.5, false, true, false, 0};
  s.report.thresholds = {{"endpoint.final_error", 0.002, std::nullopt},
                         {"endpoint.reached", 0.0, true},
                         {"run.diverged", 0.0, false},
                         {"torque.rms", 12.5, std::nullopt}};
  return s;
}

/// `s` with its task replaced by a default task of `type`.
Scenario with_task_type(Scenario s, TaskType type) {
  s.task = skelarm::TaskSpec{};
  s.task.type = type;
  return s;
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
    s.task.target = TargetSpec{{-0.3, 0.2}, "", "purple", std::nullopt};
    s.disturbances.clear();
    s.report.thresholds.clear();
    check_round_trip(s);
  }
  SECTION("multi-target reaching") {
    Scenario s = with_task_type(base, TaskType::multi_target_reaching);
    s.task.targets = {TargetSpec{{1.2, 0.4}, "A", "purple", 0.03},
                      TargetSpec{{0.3, 1.2}, "B", "teal", std::nullopt},
                      TargetSpec{{-0.4, 0.9}, "", "orange", 1e-3}};
    s.task.active = 2;
    s.task.schedule = skelarm::Schedule::linear;
    check_round_trip(s);
  }
  SECTION("every periodic curve, with IK and with resolved-rate conversion") {
    for (CurveType type : {CurveType::circle, CurveType::ellipse, CurveType::lemniscate,
                           CurveType::vertical_lemniscate, CurveType::rose}) {
      INFO(skelarm::to_string(type));
      Scenario s = with_task_type(base, TaskType::periodic_curve);
      s.task.duration = 6.0;
      s.task.curve = skelarm::default_curve_params(type);
      s.task.curve.center = {0.9, -0.1};
      s.task.curve.period = 3.0;
      switch (type) {
        case CurveType::circle:
          s.task.curve.radius = 0.15;
          s.task.curve.phase = 0.5;
          break;
        case CurveType::ellipse:
          s.task.curve.a = 0.4;
          s.task.curve.b = 0.25;
          s.task.curve.phase = -1.25;
          break;
        case CurveType::lemniscate:
          s.task.curve.a = 0.3;
          break;
        case CurveType::vertical_lemniscate:
          s.task.curve.a = 0.2;
          s.task.curve.b = 0.35;
          break;
        case CurveType::rose:
          s.task.curve.a = 0.2;
          s.task.curve.k = 5.0;
          break;
      }
      s.task.ik_method = skelarm::IkMethod::pseudoinverse;
      check_round_trip(s);
      s.task.conversion = skelarm::Conversion::resolved_rate;
      s.task.ik_method = skelarm::IkMethod::lm_sugihara;  // not read with resolved_rate
      s.task.damping = 2e-3;
      s.task.k_task = 10.0;
      s.task.reference_dt = 0.002;
      check_round_trip(s);
    }
  }
  SECTION("trajectory tracking and joint trajectory tracking") {
    Scenario s = with_task_type(base, TaskType::trajectory_tracking);
    s.task.file = "data/rec \"1\".sklog.npz";
    s.task.interpolator = skelarm::Interpolator::linear;
    s.task.ik_method = skelarm::IkMethod::nr;
    check_round_trip(s);
    s = with_task_type(base, TaskType::joint_trajectory_tracking);
    s.task.file = "/abs/path/rec.sklog.npz";
    s.task.duration = 3.0;
    check_round_trip(s);
  }
  SECTION("joint reaching") {
    Scenario s = with_task_type(base, TaskType::joint_reaching);
    s.task.q_target_deg = {100.0, -45.5};
    s.task.schedule = skelarm::Schedule::quintic;
    check_round_trip(s);
  }
  SECTION("every controller type") {
    Scenario s = base;
    s.controller = skelarm::ControllerSpec{};
    s.controller.type = ControllerType::mpc;
    s.controller.horizon = 9;
    s.controller.q_weight = {10.0, 20.0};
    s.controller.dq_weight = {0.5};
    s.controller.tau_weight = 2e-3;
    s.controller.terminal_weight = {40.0, 60.0};
    s.controller.tau_max = {30.0, 12.5};
    s.controller.limit_weight = 1e4;
    s.controller.max_iter = 7;
    s.controller.hard_limits = true;
    s.controller.endpoint_weight = 3.0;
    s.controller.mass_scale = 0.8;
    check_round_trip(s);
    s.controller.tau_max = {15.0};
    check_round_trip(s);
    s.controller.tau_max.clear();
    check_round_trip(s);
    for (ControllerType type : {ControllerType::computed_torque, ControllerType::joint_pd}) {
      s.controller = skelarm::ControllerSpec{};
      s.controller.type = type;
      s.controller.kp = {7.0};
      s.controller.kd = {0.0, 2.0};
      check_round_trip(s);
    }
  }
  SECTION("one link and four links") {
    Scenario one = base;
    one.skeleton.links.resize(1);
    one.initial = {{-5.0}, {2.0}};
    one.controller.kp = {10.0};
    check_round_trip(one);
    Scenario four = base;
    four.skeleton.links = {link(0.1, 0.5, 0.005, {0.05, 0.0}, -20.0, 30.0),
                           link(0.25, 1.0, 0.01, {0.1, 0.0}, 0.0, 120.0, 0.0),
                           link(0.25, 1.0, 0.007, {0.1, 0.0}, 0.0, 150.0),
                           link(0.15, 0.5, 0.003, {0.05, 0.0}, -20.0, 90.0, -3.0)};
    four.initial = {{15.0, 15.0, 15.0, 15.0}, {0.0, 0.0, 0.0, 0.0}};
    four.controller.kp = {1.0, 2.0, 3.0, 4.0};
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
    s.task.target->pos = {random_finite(rng), random_finite(rng)};
    s.task.target->tolerance = random_positive(rng);
    // The loader requires at least one reference interval: reference_dt <= 2·duration.
    s.task.reference_dt = s.task.duration * std::ldexp(1.0, -static_cast<int>(rng() % 40));
    s.simulator.dt = random_positive(rng);
    s.simulator.gravity = {random_finite(rng), random_finite(rng)};
    s.controller.kp = {random_positive(rng), 0.0};
    s.controller.kd = {random_positive(rng)};
    s.controller.mass_scale = random_positive(rng);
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

  s.controller.kp = {1.0};  // overwrite the existing file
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
  bad.task.target->label = "\xff";
  CHECK_THROWS_WITH(save_scenario(bad),
                    "save_scenario: task.target.label is not valid UTF-8, which TOML cannot hold");
}
