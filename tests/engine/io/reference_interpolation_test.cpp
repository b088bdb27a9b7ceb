// Tests of task.reference_interpolation (engine/sim/build_run.cpp): "cubic" reads the IK samples
// of a task-space reference through a C² cubic spline, which keeps the samples and removes the
// ripple a linear reading puts into the joint error at every sample (reference_dt apart).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/sim/build_run.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skelarm;

/// scenarios/ellipse.toml (IK every 0.02 s, simulation step 0.002 s) read with `interpolation`.
ControlledRun ellipse_with(ReferenceInterpolation interpolation) {
  Scenario s = io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios/ellipse.toml");
  auto& to = std::get<PeriodicCurveTask>(s.task.settings).to_joints;
  std::get<IkConversion>(to.method).interpolation = interpolation;
  return simulate_run(to_run_spec(s));
}

/// The ripple of the joint error e = q_ref − q: max over frames and joints of the second
/// difference |e_{k+1} − 2 e_k + e_{k−1}| (rad).
double joint_error_ripple(const StateLog& log) {
  const int q = log.index("q"), q_ref = log.index("q_ref");
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < log.frames(); ++k) {
    const Eigen::VectorXd d2 = (log.at(q_ref, k + 1) - log.at(q, k + 1)) -
                               2.0 * (log.at(q_ref, k) - log.at(q, k)) +
                               (log.at(q_ref, k - 1) - log.at(q, k - 1));
    worst = std::max(worst, d2.cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("a cubic reference interpolation cuts the joint-error ripple at least tenfold",
          "[io][reference_interpolation]") {
  const ControlledRun linear = ellipse_with(ReferenceInterpolation::linear);
  const ControlledRun cubic = ellipse_with(ReferenceInterpolation::cubic);
  REQUIRE(linear.status == RunStatus::ok);
  REQUIRE(cubic.status == RunStatus::ok);
  REQUIRE(linear.log.frames() == cubic.log.frames());
  const double ripple_linear = joint_error_ripple(linear.log);
  const double ripple_cubic = joint_error_ripple(cubic.log);
  INFO("ripple linear " << ripple_linear << " rad, cubic " << ripple_cubic << " rad");
  CHECK(ripple_linear > 0.0);
  CHECK(ripple_cubic * 10.0 <= ripple_linear);
  // Both pass through the same IK samples: every 10th frame (0.02 s / 0.002 s) is a sample.
  const int q_ref = linear.log.index("q_ref");
  for (std::size_t k = 0; k < linear.log.frames(); k += 10) {
    INFO("frame " << k);
    CHECK((linear.log.at(q_ref, k) - cubic.log.at(q_ref, k)).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("the linear reference interpolation stays the default", "[io][reference_interpolation]") {
  const Scenario s = io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios/ellipse.toml");
  const auto& to = std::get<PeriodicCurveTask>(s.task.settings).to_joints;
  CHECK(std::get<IkConversion>(to.method).interpolation == ReferenceInterpolation::linear);
  CHECK(to_string(ReferenceInterpolation::cubic) == std::string("cubic"));
  CHECK(parse_reference_interpolation("linear") == ReferenceInterpolation::linear);
  CHECK_THROWS_WITH(parse_reference_interpolation("hermite"),
                    "unknown reference interpolation 'hermite' (expected one of linear, cubic)");
}
