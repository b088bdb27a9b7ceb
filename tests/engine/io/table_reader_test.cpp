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
        "demo.toml:14:2: report: unknown section; expected one of: controller, task, name");
  root.ignore_rest();
}

TEST_CASE("scalar_or_numbers, integers and unconsumed_keys", "[io][toml]") {
  TableReader root = TableReader::parse(R"(kp = 200
kd = [30, 20.5]
size = [640, 480]
half = [640, 0.5]
big = 9007199254740993
inline = { a = 1 }
[section]
)",
                                        "more.toml");
  CHECK(root.unconsumed_keys() ==
        std::vector<std::string>{"kp", "kd", "size", "half", "big", "inline", "section"});
  // A scalar stays one value (the caller expands it); an array has one value per joint.
  CHECK(root.value("kp", "").scalar_or_numbers(2) == std::vector<double>{200});
  CHECK(root.value("kd", "").scalar_or_numbers(2) == std::vector<double>{30, 20.5});
  CHECK(error_of([&] {
          root.value("kd", "").scalar_or_numbers(3, NumberRule::non_negative(), "(one per joint)");
        }) ==
        "more.toml:2:6: kd: expected a number >= 0 or an array of 3 numbers (one per joint), got "
        "an array of 2 values");
  CHECK(root.value("size", "").integers(2, NumberRule::at_least(1)) ==
        std::vector<std::int64_t>{640, 480});
  CHECK(error_of([&] { root.value("half", "").integers(2, {}, "[width, height]"); }) ==
        "more.toml:4:14: half[1]: expected an integer, got 0.5");
  CHECK(error_of([&] { root.value("half", "").integers(3, {}, "[w, h, d]"); }) ==
        "more.toml:4:8: half: expected 3 integers [w, h, d], got an array of 2 values");
  CHECK(root.unconsumed_keys() == std::vector<std::string>{"big", "inline", "section"});
  // An integer a double cannot hold exactly is rounded, as a float literal would be.
  CHECK(root.number("big") == 9007199254740992.0);
  // An inline table is a key; a [table] header is a section.
  root.ignore("section");
  CHECK(error_of([&] { root.finish(); }) ==
        "more.toml:6:1: inline: unknown key; expected one of: kp, kd, size, half, big, section");
  root.ignore("inline");
  CHECK(root.unconsumed_keys().empty());
  root.finish();
}

TEST_CASE("malformed headers and arrays are located syntax errors", "[io][toml]") {
  // toml++ 3.3 breaks a stated precondition of its parser on these (an assertion in a build
  // with assertions); the library the project links reports them as errors.
  const auto syntax_error = [](const std::string& text) {
    return error_of([&] { (void)TableReader::parse(text, "h.toml"); });
  };
  const std::string expected =
      "Error while parsing key: expected bare key starting character or string delimiter, saw ";
  CHECK(syntax_error("[&") == "h.toml:1:2: " + expected + "'&'");
  CHECK(syntax_error("a = 1\n  [[[1]]]\n") == "h.toml:2:5: " + expected + "'['");
  CHECK(syntax_error("[ \t\n") == "h.toml:1:4: " + expected + "'\\n'");
  CHECK(syntax_error("[[\x01x]]") == "h.toml:1:3: " + expected + "'\\u0001'");
  CHECK(syntax_error("\xEF\xBB\xBF[\xC3\xA9]") ==
        "h.toml:1:2: unexpected character '\xC3\xA9'; outside strings and comments TOML allows "
        "only ASCII characters");
  CHECK(syntax_error("[\xFF]") == "h.toml:1:1: Encountered invalid utf-8 sequence");
  CHECK(syntax_error("a = [ }") ==
        "h.toml:1:7: Error while parsing value: could not determine "
        "value type");
  CHECK(syntax_error("a = { b = [2 } }") ==
        "h.toml:1:14: Error while parsing array: expected comma or closing ']', saw '}'");
  CHECK(syntax_error("b = 1979-05-27Tx") ==
        "h.toml:1:5: Error while parsing value: could not determine value type");
  // Brackets and non-ASCII text inside strings and comments are fine.
  TableReader ok = TableReader::parse(R"(a = "[&" # [&
b = '''
[&
'''
c = """
[[[1]]] \"""
"""
d = [
  [1], # [&
  ['[&'],
]
e = { f = "[&", g = [{}, { h = [1] }] }
["g".'h']
[[i]]
)",
                                      "ok.toml");
  CHECK(ok.keys() == std::vector<std::string>{"a", "b", "c", "d", "e", "g", "i"});
  ok.ignore_rest();
  CHECK(syntax_error("[ [a]]") ==
        "h.toml:1:3: Error while parsing table header: [[array-of-table]] "
        "brackets must be contiguous (i.e. [ [ this ] ] is prohibited)");
}

TEST_CASE("characters toml++ 3.3's whitespace lookup cannot take are errors, not UB",
          "[io][toml]") {
  const auto syntax_error = [](const std::string& text) {
    return error_of([&] { (void)TableReader::parse(text, "w.toml"); });
  };
  // Outside strings and comments (never valid TOML).
  CHECK(syntax_error("dt = 0.002\xC2\xB0\n") ==
        "w.toml:1:11: unexpected character '\xC2\xB0'; outside strings and comments TOML allows "
        "only ASCII characters");
  CHECK(syntax_error("a = 1\nd\xC2\xB7t = 1\n") ==
        "w.toml:2:2: unexpected character '\xC2\xB7'; outside strings and comments TOML allows "
        "only ASCII characters");
  // After a backslash in a multi-line basic string (never a valid escape).
  CHECK(syntax_error("a = \"\"\"\\\xC2\xA7\"\"\"\n") ==
        "w.toml:1:9: Error while parsing string: unknown escape sequence '\\\xC2\xA7'");
  // Right after a line-ending backslash: valid TOML, but toml++ 3.3 cannot read it.
  CHECK(syntax_error("a = \"\"\"\\\n   \xC3\xA9t\xC3\xA9\"\"\"\n") ==
        "w.toml:2:4: the TOML library (toml++ 3.3) cannot read '\xC3\xA9' as the first character "
        "after a line-ending backslash; put it on the backslash's line or write it as \\u00E9");
  // An earlier error is still the one reported.
  CHECK(syntax_error("a = = 1\nb = 1\xC2\xB0\n") ==
        "w.toml:1:5: Error while parsing value: could not determine value type");
  // Non-ASCII text in strings and comments is fine, also after other escapes.
  TableReader ok = TableReader::parse(
      "a = \"\xC2\xB0\xC3\xA9\xE6\xBC\xA2\" # \xC2\xB0 \xE6\xBC\xA2\n"
      "b = \"\"\"\n\xC2\xA7\n\\\"\xC2\xA7\"\"\"\n"
      "c = '\xC2\xA7'\n"
      "d = '''\xC2\xA7'''\n"
      "e = \"\"\"\\\n  x\xC2\xA7\"\"\"\n",
      "ok.toml");
  CHECK(ok.string("a") == "\xC2\xB0\xC3\xA9\xE6\xBC\xA2");
  CHECK(ok.string("b") == "\xC2\xA7\n\"\xC2\xA7");
  CHECK(ok.string("e") == "x\xC2\xA7");
  ok.ignore_rest();
}
