// Tests of engine/io/table_reader.cpp: the typed, located accessors the scenario loader is
// built from (including those the robot reader does not use yet).

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "engine/io/detail/table_reader.hpp"
#include "engine/io/input_error.hpp"

namespace {

using skelarm::io::InputError;
using skelarm::io::detail::NumberRule;
using skelarm::io::detail::TableReader;
using skelarm::io::detail::ValueKind;

const char* const kScenario = R"(name = "demo"

[controller]
type = "computed_torque"
kp = 200
kd = [30, 20.5]
horizon = 6
hard_limits = true

[task]
target = { pos = [0.55, 1.21], tolerance = 0.02 }
targets = [[1.2, 0.4], { pos = [0.3, 1.2], label = "B" }]

[report.thresholds]
"endpoint.final_error" = 0.002
"endpoint.reached" = true
)";

/// The what() of the InputError `f` throws.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("NumberRule describes itself as messages say it", "[io][toml]") {
  CHECK(NumberRule::any().describe() == "a number");
  CHECK(NumberRule::positive().describe() == "a number > 0");
  CHECK(NumberRule::non_negative().describe() == "a number >= 0");
  CHECK(NumberRule::at_least(1).describe(true) == "an integer >= 1");
  CHECK(NumberRule::between(0, 0.5).describe() == "a number in [0, 0.5]");
  CHECK(NumberRule::positive().accepts(1e-300));
  CHECK_FALSE(NumberRule::positive().accepts(0.0));
  CHECK_FALSE(NumberRule::any().accepts(std::numeric_limits<double>::infinity()));
}

TEST_CASE("typed accessors read and consume keys", "[io][toml]") {
  TableReader root = TableReader::parse(kScenario, "demo.toml");
  CHECK(root.keys() == std::vector<std::string>{"name", "controller", "task", "report"});
  CHECK(root.string("name") == "demo");

  TableReader c = root.table("controller");
  CHECK(c.key_path() == "controller");
  CHECK(c.string_one_of("type", {"computed_torque", "joint_pd"}) == "computed_torque");
  CHECK(c.number_or_list("kp", 2, NumberRule::non_negative()) == std::vector<double>{200, 200});
  CHECK(c.number_or_list("kd", 2) == std::vector<double>{30, 20.5});
  CHECK(c.integer("horizon", NumberRule::at_least(1)) == 6);
  CHECK(c.boolean_or("hard_limits", false));
  CHECK(c.number_or("tau_weight", 1e-3) == 1e-3);
  CHECK_FALSE(c.optional_number("tau_max"));
  CHECK(c.string_one_of_or("schedule", "minimum_jerk", {"linear", "minimum_jerk"}) ==
        "minimum_jerk");
  c.finish();

  TableReader task = root.table("task");
  // A value that is an array or a table: branch on its kind.
  const auto target = task.value("target", "[x, y] or a target table");
  REQUIRE(target.kind() == ValueKind::table);
  TableReader t = target.table();
  CHECK(t.key_path() == "task.target");
  CHECK(t.vec2("pos") == Eigen::Vector2d(0.55, 1.21));
  CHECK(t.number("tolerance", NumberRule::positive()) == 0.02);
  t.finish();
  const auto targets = task.value("targets", "a list of targets").elements();
  REQUIRE(targets.size() == 2);
  CHECK(targets[0].kind() == ValueKind::array);
  CHECK(targets[0].vec2() == Eigen::Vector2d(1.2, 0.4));
  CHECK(targets[1].key_path() == "task.targets[1]");
  TableReader b = targets[1].table();
  CHECK(b.vec2("pos") == Eigen::Vector2d(0.3, 1.2));
  CHECK(b.string("label") == "B");
  b.finish();
  task.finish();

  TableReader report = root.table("report");
  TableReader thresholds = report.table("thresholds");
  CHECK(thresholds.keys() == std::vector<std::string>{"endpoint.final_error", "endpoint.reached"});
  CHECK(thresholds.child_path("endpoint.final_error") ==
        "report.thresholds.\"endpoint.final_error\"");
  CHECK(thresholds.where("endpoint.reached") ==
        "demo.toml:16:22: report.thresholds.\"endpoint.reached\"");
  thresholds.ignore_rest();
  report.finish();
  root.finish();
}

TEST_CASE("accessor errors are located and say expected/got", "[io][toml]") {
  TableReader root = TableReader::parse(kScenario, "demo.toml");
  TableReader c = root.table("controller");
  CHECK(error_of([&] { c.number_or_list("type", 2); }) ==
        "demo.toml:4:8: controller.type: expected a number or an array of 2 numbers, got a "
        "string \"computed_torque\"");
  CHECK(error_of([&] { c.number_or_list("kd", 3); }) ==
        "demo.toml:6:6: controller.kd: expected a number or an array of 3 numbers, got an array "
        "of 2 values");
  CHECK(error_of([&] {
          c.string_one_of("type", {"joint_pd", "mpc"});
        }) ==
        "demo.toml:4:8: controller.type: expected one of \"joint_pd\", \"mpc\", got "
        "\"computed_torque\"");
  CHECK(error_of([&] { c.integer("kd"); }) ==
        "demo.toml:6:6: controller.kd: expected an integer, got an array of 2 values");
  CHECK(error_of([&] { c.integer("horizon", NumberRule::at_least(10)); }) ==
        "demo.toml:7:11: controller.horizon: expected an integer >= 10, got 6");
  CHECK(error_of([&] { c.boolean("kp"); }) ==
        "demo.toml:5:6: controller.kp: expected true or false, got 200");
  CHECK(error_of([&] { c.string("max_iter"); }) ==
        "demo.toml:3:1: controller.max_iter: missing required key; expected a string");
  CHECK(error_of([&] { c.fail("kp", "kp has 3 values but the arm has 2 joints"); }) ==
        "demo.toml:5:6: controller.kp: kp has 3 values but the arm has 2 joints");
  // Unknown keys: what was asked for so far is listed.
  CHECK(error_of([&] { c.finish(); }) ==
        "demo.toml:8:1: controller.hard_limits: unknown key; expected one of: type, kd, horizon, "
        "kp, max_iter");
  c.ignore_rest();

  TableReader task = root.table("task");
  TableReader t = task.table("target");
  CHECK(error_of([&] { t.finish(); }) ==
        "demo.toml:11:12: task.target.pos: unknown key; this table takes no keys");
  t.ignore_rest();
  task.ignore_rest();
  // An unknown top-level section.
  root.ignore("name");
  CHECK(error_of([&] { root.finish(); }) ==
        "demo.toml:14:2: report: unknown key; expected one of: controller, task, name");
  root.ignore_rest();
}
