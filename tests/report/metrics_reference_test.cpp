// compute_metrics against the reference implementation's published figures of reach.toml
// (scenarios.json, meta.metrics): our own computed-torque run, and the reference's own log.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "engine/io/meta_toml.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "report/metrics.hpp"
#include "report/products.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
using Catch::Matchers::WithinRel;

namespace {

// The reference README: statistics of the computed-torque run agree to 1e-6 relative.
constexpr double kStatRelTol = 1e-6;

const nlohmann::json* reach_run(const nlohmann::json& ref) {
  for (const nlohmann::json& run : ref.at("runs"))
    if (run.at("name") == "example:reach.toml") return &run;
  return nullptr;
}

void check_statistics(const report::TrackingError& e, const nlohmann::json& expected) {
  INFO(expected.at("definition").get<std::string>());
  REQUIRE(e.stats.has_value());
  const report::ErrorStatistics& s = *e.stats;
  CHECK_THAT(s.rms_norm, WithinRel(expected.at("rms_norm").get<double>(), kStatRelTol));
  CHECK_THAT(s.max_norm, WithinRel(expected.at("max_norm").get<double>(), kStatRelTol));
  CHECK_THAT(s.mean_norm, WithinRel(expected.at("mean_norm").get<double>(), kStatRelTol));
  CHECK_THAT(s.final_norm, WithinRel(expected.at("final_norm").get<double>(), kStatRelTol));
  const auto rms = expected.at("rms_per_component").get<std::vector<double>>();
  const auto max_abs = expected.at("max_abs_per_component").get<std::vector<double>>();
  REQUIRE(s.rms.size() == rms.size());
  REQUIRE(s.max_abs.size() == max_abs.size());
  for (std::size_t j = 0; j < rms.size(); ++j) {
    CHECK_THAT(s.rms[j], WithinRel(rms[j], kStatRelTol));
    CHECK_THAT(s.max_abs[j], WithinRel(max_abs[j], kStatRelTol));
  }
}

void check_reach_figures(const report::Metrics& m, const nlohmann::json& run) {
  INFO("joint_tracking_error");
  check_statistics(m.joint_error, run.at("joint_tracking_error"));
  INFO("endpoint_tracking_error");
  check_statistics(m.endpoint_error, run.at("endpoint_tracking_error"));
  const report::EndpointMetrics& e = m.endpoint;
  REQUIRE(e.final_error.has_value());
  CHECK_THAT(*e.final_error, WithinRel(run.at("final_endpoint_error").get<double>(), kStatRelTol));
  REQUIRE(e.min_error.has_value());
  CHECK_THAT(*e.min_error, WithinRel(run.at("min_endpoint_error").get<double>(), kStatRelTol));
  REQUIRE(e.tolerance.has_value());
  CHECK(*e.tolerance == run.at("tolerance").get<double>());
  REQUIRE(e.first_time_within_tolerance.has_value());
  CHECK_THAT(*e.first_time_within_tolerance,
             WithinRel(run.at("first_time_within_tolerance").get<double>(), kStatRelTol));
  REQUIRE(e.settle_time.has_value());
  CHECK_THAT(*e.settle_time,
             WithinRel(run.at("settle_time_within_tolerance").get<double>(), kStatRelTol));
  REQUIRE(e.reached == true);
  const auto start = run.at("start_endpoint").get<std::vector<double>>();
  REQUIRE(e.start.has_value());
  CHECK_THAT(e.start->x(), WithinRel(start[0], kStatRelTol));
  CHECK_THAT(e.start->y(), WithinRel(start[1], kStatRelTol));
  const auto final = run.at("final_endpoint").get<std::vector<double>>();
  REQUIRE(e.final.has_value());
  CHECK_THAT(e.final->x(), WithinRel(final[0], kStatRelTol));
  CHECK_THAT(e.final->y(), WithinRel(final[1], kStatRelTol));
  const auto tau = run.at("max_abs_tau").get<std::vector<double>>();
  REQUIRE(m.torque.peak_abs_per_joint.size() == tau.size());
  for (std::size_t j = 0; j < tau.size(); ++j)
    CHECK_THAT(m.torque.peak_abs_per_joint[j], WithinRel(tau[j], kStatRelTol));
  CHECK(m.run.frames == run.at("frames").get<std::size_t>());
}

}  // namespace

TEST_CASE("the project's reach.toml describes the reference run plus report settings",
          "[metrics]") {
  const auto ref_file = test::reference_path("examples/reach.toml");
  if (!std::filesystem::exists(ref_file)) {
    SKELARM_SKIP("reference fixture " << ref_file.string()
                                      << " not found: conformance test skipped");
    return;
  }
  const Scenario reference = io::load_scenario(ref_file);
  Scenario ours =
      io::load_scenario(std::filesystem::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
  CHECK_FALSE(ours.report.thresholds.empty());
  // Only what the run does matters: rendering and thresholds do not change the physics.
  ours.render = reference.render;
  ours.report = reference.report;
  CHECK(ours == reference);
}

TEST_CASE("metrics of a computed-torque reach.toml run match the reference figures", "[metrics]") {
  const auto ref = test::load_reference_json("scenarios.json");
  if (!ref) return;
  const nlohmann::json* run = reach_run(*ref);
  REQUIRE(run != nullptr);
  const Scenario s = io::load_scenario(test::reference_path("examples/reach.toml"));
  REQUIRE(s.controller.type() == ControllerType::computed_torque);
  BuiltRun built = build_run(s);
  ControlledRun result =
      simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  REQUIRE(result.status == RunStatus::ok);
  result.log.extra["run"] = io::to_meta(io::run_record(built, result));
  const report::RunFacts facts = report::run_facts(s, built, result.log);
  const report::Metrics m =
      report::compute_metrics(report::metrics_input(facts, result.log, {.scenario = s.name}));
  check_reach_figures(m, *run);
  CHECK(m.run.controller == "computed_torque");
  CHECK(m.run.task == "reaching");
  CHECK(m.ik.samples == built.ik_health.samples);
  CHECK(m.ik.not_converged == 0);
  CHECK_FALSE(m.mpc.has_value());
}

TEST_CASE("metrics of the reference implementation's own log match its figures", "[metrics]") {
  const auto ref = test::load_reference_json("scenarios.json");
  if (!ref) return;
  const nlohmann::json* run = reach_run(*ref);
  REQUIRE(run != nullptr);
  const StateLog log = io::read_state_log(test::reference_path("reach_computed_torque.sklog.npz"));
  // Its channels are time, q, dq, tau, q_ref, error: no tip, no mpc_*.
  REQUIRE(log.find("tip") < 0);
  REQUIRE(log.arm.has_value());
  // The task reference comes from the scenario embedded in the log.
  const MetaValue* config = log.extra.find("source_config");
  REQUIRE(config != nullptr);
  const Scenario s = io::parse_scenario(io::meta_to_toml(*config), "source_config.toml");
  const BuiltRun built = build_run(s);
  REQUIRE(built.task != nullptr);
  report::MetricsInput in{.log = log, .arm = *log.arm};
  in.task = built.task.get();
  const std::optional<TargetSpec> target = active_target(s);
  REQUIRE(target.has_value());
  in.target = report::ReachTarget{target->pos, target->tolerance};
  in.controller = log.producer;
  in.task_name = "reaching";
  const report::Metrics m = report::compute_metrics(in);
  check_reach_figures(m, *run);
  CHECK_FALSE(m.ik.samples.has_value());
  CHECK(report::unavailable_reason(m, "ik.max_residual") ==
        "the joint reference was not converted by IK");
}
