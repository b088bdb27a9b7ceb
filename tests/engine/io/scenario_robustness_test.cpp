// Robustness of parse_scenario on hostile input (what the libFuzzer target feeds it): every
// truncation and seeded random mutations of real scenarios either parse or throw InputError,
// and what parses saves and loads back equal.

#include <catch2/catch.hpp>
#include <filesystem>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "engine/io/scenario_file.hpp"
#include "scenario_test_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

/// Parses `text`; fails the test on anything but success or an InputError. Returns whether
/// it parsed.
bool parses_or_input_error(const std::string& text) {
  try {
    const skelarm::Scenario s = skelarm::io::parse_scenario(text, "fuzz.toml");
    // What loads saves and loads back.
    const skelarm::Scenario back =
        skelarm::io::parse_scenario(skelarm::io::save_scenario(s), "fuzz.toml");
    CHECK(back == s);
    return true;
  } catch (const skelarm::io::InputError& e) {
    CHECK(std::string(e.what()).rfind("fuzz.toml", 0) == 0);
    return false;
  } catch (const std::exception& e) {
    FAIL_CHECK("unexpected " << typeid(e).name() << ": " << e.what() << "\ninput:\n" << text);
    return false;
  }
}

std::vector<std::string> seeds() {
  std::vector<std::string> out = {skelarm::test::kMinimal};
  for (const fs::path& dir :
       {skelarm::test::reference_path("examples"), fs::path(SKELARM_SOURCE_DIR) / "scenarios"}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().extension() == ".toml")
        out.push_back(skelarm::test::read_text(entry.path()));
  }
  return out;
}

}  // namespace

TEST_CASE("every truncation of a scenario parses or is an InputError", "[io][scenario][fuzz]") {
  for (const std::string& seed : seeds())
    for (std::size_t n = 0; n <= seed.size(); ++n)
      (void)parses_or_input_error(seed.substr(0, n));
}

TEST_CASE("random mutations parse or are an InputError", "[io][scenario][fuzz]") {
  const std::vector<std::string> inputs = seeds();
  // Bytes that matter to TOML and to the loader, plus arbitrary ones.
  static const char kAlphabet[] = "[]{}=,.\"'#\n\r\t -+0123456789eE_abcxyz\\\x00\x7f\x80\xc3\xff";
  const std::string alphabet(kAlphabet, sizeof kAlphabet - 1);
  const std::vector<std::string> tokens = {"nan",
                                           "inf",
                                           "-inf",
                                           "1e308",
                                           "-1e308",
                                           "1e-320",
                                           "0",
                                           "-0.0",
                                           "9223372036854775807",
                                           "true",
                                           "[]",
                                           "{}",
                                           "[[1]]",
                                           "\"\"",
                                           "[task]",
                                           "[[disturbance]]",
                                           "type = \"mpc\"",
                                           "k = 1e300",
                                           "active = 99999999999",
                                           "[report.thresholds]\na.b.c.d = 1\n"};
  std::mt19937_64 rng(7);
  int parsed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = inputs[rng() % inputs.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        case 2:
          text.insert(at, tokens[rng() % tokens.size()]);
          break;
        default:
          text[at] = static_cast<char>(rng() % 256);
      }
    }
    parsed += parses_or_input_error(text) ? 1 : 0;
  }
  CHECK(parsed > 0);  // the mutations also reach the checks past the TOML syntax
}

TEST_CASE("deep nesting and long keys do not overflow or hang", "[io][scenario][fuzz]") {
  (void)parses_or_input_error(skelarm::test::kMinimal + "[report.thresholds]\n" +
                              std::string(5000, 'x') + " = 1\n");
  (void)parses_or_input_error(skelarm::test::kMinimal + "x = " + std::string(100000, '[') + "\n");
  (void)parses_or_input_error(skelarm::test::kMinimal + "x = " + std::string(100000, '{') + "\n");
  std::string dotted = "[report.thresholds]\nendpoint";
  for (int i = 0; i < 2000; ++i)
    dotted += ".a";
  (void)parses_or_input_error(skelarm::test::kMinimal + dotted + " = 1\n");
  (void)parses_or_input_error(std::string("\0\0\0", 3));
}

TEST_CASE("inputs the fuzzer found", "[io][scenario][fuzz]") {
  const std::string task = "[task]\ntype = \"periodic_curve\"\ncurve = \"ellipse\"\n";
  const std::string controller = "[controller]\ntype = \"joint_pd\"\n";
  // toml++ 3.3 preconditions broken by malformed headers, arrays and dates.
  for (const char* text : {"[&", "[[[1]]]", "[\n", "a = [ }", "b = 1979-05-27Tx"})
    CHECK_FALSE(parses_or_input_error(text));
  // Code points toml++ 3.3's whitespace lookup cannot take (undefined behaviour in it).
  CHECK_FALSE(parses_or_input_error(skelarm::test::kTwoLinks + "[task]\nty\xC2\xB7pe = 1\n"));
  CHECK_FALSE(parses_or_input_error(skelarm::test::kMinimal + "[simulator]\ndt = 0.002\xC2\xB0\n"));
  CHECK_FALSE(parses_or_input_error(skelarm::test::kMinimal + "x = \"\"\"\\\n\xC2\xA7\"\"\"\n"));
  // An integer no double holds exactly (toml++'s value<double>() refuses it).
  const std::string big =
      skelarm::test::kTwoLinks + task + "a = 5555555555555555555\n" + controller;
  REQUIRE(parses_or_input_error(big));
  const skelarm::Scenario parsed = skelarm::io::parse_scenario(big, "big.toml");
  CHECK(std::get<skelarm::PeriodicCurveTask>(parsed.task.settings).curve.a ==
        5555555555555555555.0);
}
