// Tests of engine/io/run_record.cpp: [extra.run] written and read back, the reference
// implementation's short record, the record of a real run, and located errors.
#include "engine/io/run_record.hpp"

#include <catch2/catch.hpp>
#include <filesystem>

#include "engine/io/input_error.hpp"
#include "engine/io/npy.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/model/arm_model.hpp"

using skelarm::MetaValue;
using skelarm::RunStatus;
using skelarm::io::read_run_record;
using skelarm::io::RunRecord;
using skelarm::io::to_meta;
using Table = MetaValue::Table;
using Array = MetaValue::Array;

namespace {

/// [extra] holding `run` as its "run" table.
MetaValue extra_with(MetaValue run) {
  MetaValue extra;
  extra["run"] = std::move(run);
  return extra;
}

std::string error_of(const MetaValue& run) {
  try {
    (void)read_run_record(extra_with(run), "log.sklog.npz");
  } catch (const skelarm::io::InputError& e) {
    return e.what();
  }
  return "(no exception)";
}

std::vector<std::string> keys_of(const MetaValue& t) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : t.table())
    keys.push_back(k);
  return keys;
}

}  // namespace

TEST_CASE("run_record: to_meta writes the keys in order and reads back", "[io][run_record]") {
  const RunRecord diverged{.duration = 2.0,
                           .dt = 0.002,
                           .gravity = Eigen::Vector2d(0.0, -9.81),
                           .enforce_limits = false,
                           .status = RunStatus::diverged,
                           .diverged_at = 0.014,
                           .reason = "non-finite torque",
                           .limit_contacts = 3,
                           .ik_not_converged = 0,
                           .ik_max_residual = 1e-9};
  const MetaValue meta = to_meta(diverged);
  CHECK(keys_of(meta) == std::vector<std::string>{"duration", "dt", "grav_vec", "enforce_limits",
                                                  "status", "diverged_at", "reason",
                                                  "limit_contacts", "ik_not_converged",
                                                  "ik_max_residual"});
  CHECK(*meta.find("grav_vec") == MetaValue(Array{0.0, -9.81}));
  CHECK(*meta.find("status") == MetaValue("diverged"));
  CHECK(*meta.find("limit_contacts") == MetaValue(std::int64_t{3}));
  const std::optional<RunRecord> back = read_run_record(extra_with(meta));
  REQUIRE(back.has_value());
  CHECK(*back == diverged);
  CHECK(back->diverged());

  RunRecord ok = diverged;
  ok.status = RunStatus::ok;
  ok.diverged_at.reset();
  ok.reason.reset();
  CHECK(keys_of(to_meta(ok)).size() == 8);  // no diverged_at, no reason
  CHECK(read_run_record(extra_with(to_meta(ok))) == ok);
}

TEST_CASE("run_record: the reference implementation's record and logs without one",
          "[io][run_record]") {
  const MetaValue python = Table{{"duration", 2.0},
                                 {"dt", 0.002},
                                 {"grav_vec", Array{0.0, 0.0}},
                                 {"enforce_limits", true},
                                 {"future_key", "kept in [extra], not read"}};
  const std::optional<RunRecord> r = read_run_record(extra_with(python));
  REQUIRE(r.has_value());
  CHECK(r->duration == 2.0);
  CHECK(r->gravity == Eigen::Vector2d::Zero().eval());
  CHECK_FALSE(r->status.has_value());
  CHECK_FALSE(r->diverged());  // no status: the run completed
  CHECK(read_run_record(MetaValue()) == std::nullopt);
  // Integers are numbers too.
  const std::optional<RunRecord> ints =
      read_run_record(extra_with(Table{{"duration", 2}, {"grav_vec", Array{0, -10}}}));
  REQUIRE(ints.has_value());
  CHECK(ints->gravity == Eigen::Vector2d(0.0, -10.0));
}

TEST_CASE("run_record: the record of a real run", "[io][run_record]") {
  skelarm::Scenario s = skelarm::io::load_scenario(std::filesystem::path(SKELARM_SOURCE_DIR) /
                                                   "scenarios" / "reach.toml");
  skelarm::BuiltRun built = skelarm::build_run(s);
  const skelarm::ControlledRun run =
      skelarm::simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  const RunRecord r = skelarm::io::run_record(built, run);
  CHECK(r.duration == built.options.duration);
  CHECK(r.dt == built.options.dt);
  CHECK(r.gravity == built.plant.gravity());
  CHECK(r.status == RunStatus::ok);
  CHECK_FALSE(r.diverged_at.has_value());
  CHECK(r.ik_not_converged == built.ik_health.not_converged);
}

TEST_CASE("run_record: a malformed [extra.run] names the key", "[io][run_record]") {
  const std::string p = "log.sklog.npz: extra.run";
  CHECK(error_of(Table{{"grav_vec", Array{0.0}}}) ==
        p + ".grav_vec: expected 2 finite numbers [x, y], got an array of 1");
  CHECK(error_of(Table{{"grav_vec", Array{0.0, "down"}}}) ==
        p + ".grav_vec: expected 2 finite numbers [x, y], got a string at [1]");
  CHECK(error_of(Table{{"grav_vec", Array{std::nan(""), 1.0}}}) ==
        p + ".grav_vec: expected 2 finite numbers [x, y], got a non-finite number at [0]");
  CHECK(error_of(Table{{"status", "completed"}}) ==
        p + ".status: expected \"ok\" or \"diverged\", got \"completed\"");
  CHECK(error_of(Table{{"dt", "fast"}}) == p + ".dt: expected a number, got a string");
  CHECK(error_of(Table{{"limit_contacts", 1.5}}) ==
        p + ".limit_contacts: expected an integer, got a float");
  CHECK(error_of(Table{{"enforce_limits", 1}}) ==
        p + ".enforce_limits: expected true or false, got an integer");
  CHECK(error_of(MetaValue(3.0)) == p + ": expected a table, got a float");
}

TEST_CASE("run_record: read_state_log rejects a malformed grav_vec as a format error",
          "[io][run_record][statelog]") {
  skelarm::StateLog log;
  log.arm = skelarm::default_two_link_arm();
  log.add_channel(
      {.name = "q", .width = 2, .unit = "rad", .label = "angle", .columns = {"a", "b"}});
  log.begin_frame(0.0);
  log.set(0, Eigen::Vector2d(0.1, 0.2));
  log.extra["run"] = Table{{"grav_vec", Array{0.0, "down"}}};
  const std::vector<std::uint8_t> bytes = skelarm::io::write_state_log_bytes(log);
  CHECK_THROWS_MATCHES(
      skelarm::io::read_state_log_bytes(bytes, "g.sklog.npz"), skelarm::io::LogFormatError,
      Catch::Matchers::Message("g.sklog.npz: __meta__.npy: extra.run.grav_vec: expected 2 finite "
                               "numbers [x, y], got a string at [1]"));
}
