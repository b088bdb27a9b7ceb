// junit.xml: counts, test-case names, failure messages, escaping; well-formedness and the
// parsed values checked by an independent XML parser (Python's xml.etree).
#include "report/junit.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include "support/skip.hpp"

using namespace skelarm;

namespace {

constexpr const char* kPython = "/usr/bin/python3";

// Parses argv[1] with ElementTree (raises on malformed XML) and writes the tree as JSON to
// argv[2]: suites with their attributes, test cases with attributes and failure details.
constexpr const char* kDumpScript = R"(
import json, sys, xml.etree.ElementTree as E
root = E.parse(sys.argv[1]).getroot()
out = {"tag": root.tag, "attrib": root.attrib, "suites": []}
for s in root:
    cases = []
    for c in s:
        f = c.find("failure")
        props = {p.get("name"): p.get("value") for p in c.iter("property")}
        cases.append({"tag": c.tag, "attrib": c.attrib, "properties": props,
                      "failure": None if f is None else {"attrib": f.attrib, "text": f.text}})
    out["suites"].append({"tag": s.tag, "attrib": s.attrib, "cases": cases})
json.dump(out, open(sys.argv[2], "w"))
)";

/// The parsed document, or nullopt (with a WARN) when Python is not installed.
std::optional<nlohmann::json> parse_with_python(const std::string& xml, const std::string& tag) {
  if (!std::filesystem::exists(kPython)) {
    SKELARM_SKIP(kPython << " not found: XML well-formedness check skipped");
    return std::nullopt;
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("skelarm_junit_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto xml_file = dir / "junit.xml", script = dir / "dump.py", out = dir / "tree.json";
  std::ofstream(xml_file, std::ios::binary) << xml;
  std::ofstream(script) << kDumpScript;
  const std::string cmd =
      std::string(kPython) + " " + script.string() + " " + xml_file.string() + " " + out.string();
  const int rc = std::system(cmd.c_str());
  INFO(xml);
  REQUIRE(rc == 0);
  std::ifstream in(out);
  nlohmann::json tree = nlohmann::json::parse(in);
  std::filesystem::remove_all(dir);
  return tree;
}

report::ThresholdResult result(std::string metric, double bound, bool passed, std::string message) {
  report::ThresholdResult r;
  r.threshold =
      report::Threshold{std::move(metric), report::Threshold::Op::le, bound, false, "scenario"};
  r.passed = passed;
  r.message = std::move(message);
  return r;
}

}  // namespace

TEST_CASE("junit_xml: one test case per threshold plus 'run completes'", "[metrics]") {
  const std::vector<report::ThresholdResult> results = {
      result("endpoint.final_error", 1e-4, true, "endpoint.final_error = 1.85e-05 <= 0.0001"),
      result("joint_error.rms_norm", 2e-4, false,
             "joint_error.rms_norm = 0.0003 exceeds the bound 0.0002")};
  const std::string xml = report::junit_xml("reach", results, std::nullopt, 1.5);
  CHECK_THAT(xml, Catch::StartsWith("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites"));
  const auto tree = parse_with_python(xml, "counts");
  if (!tree) return;
  const nlohmann::json& t = *tree;
  CHECK(t["tag"] == "testsuites");
  CHECK(t["attrib"]["tests"] == "3");
  CHECK(t["attrib"]["failures"] == "1");
  REQUIRE(t["suites"].size() == 1);
  const nlohmann::json& suite = t["suites"][0];
  CHECK(suite["tag"] == "testsuite");
  CHECK(suite["attrib"]["name"] == "reach");
  CHECK(suite["attrib"]["tests"] == "3");
  CHECK(suite["attrib"]["failures"] == "1");
  CHECK(suite["attrib"]["errors"] == "0");
  CHECK(suite["attrib"]["time"] == "1.5");
  const nlohmann::json& cases = suite["cases"];
  REQUIRE(cases.size() == 3);
  for (const nlohmann::json& c : cases) {
    CHECK(c["tag"] == "testcase");
    CHECK(c["attrib"]["classname"] == "reach");
    CHECK(c["attrib"].contains("time"));
  }
  CHECK(cases[0]["attrib"]["name"] == "run completes");
  CHECK(cases[0]["failure"].is_null());
  // The name is the metric alone (a tuned bound keeps the test's history); the bound is in the
  // properties and the failure; every case carries the run's wall time.
  CHECK(cases[1]["attrib"]["name"] == "endpoint.final_error");
  CHECK(cases[1]["attrib"]["time"] == "1.5");
  CHECK(cases[1]["properties"]["threshold"] == "endpoint.final_error <= 1e-04");
  CHECK(cases[1]["properties"]["source"] == "scenario");
  CHECK(cases[1]["failure"].is_null());
  CHECK(cases[2]["attrib"]["name"] == "joint_error.rms_norm");
  CHECK(cases[2]["attrib"]["time"] == "1.5");
  CHECK(cases[2]["properties"]["threshold"] == "joint_error.rms_norm <= 2e-04");
  CHECK(cases[2]["failure"]["attrib"]["message"] ==
        "joint_error.rms_norm = 0.0003 exceeds the bound 0.0002");
  CHECK(cases[2]["failure"]["attrib"]["type"] == "threshold");
  CHECK(cases[2]["failure"]["text"] ==
        "joint_error.rms_norm = 0.0003 exceeds the bound 0.0002\nmetric: joint_error.rms_norm\n"
        "threshold: joint_error.rms_norm <= 2e-04\nsource: scenario");
}

TEST_CASE("junit_xml: a diverged run fails 'run completes'", "[metrics]") {
  const std::string xml = report::junit_xml(
      "reach", {}, report::Divergence{0.5, "non-finite torque from ComputedTorque"});
  const auto tree = parse_with_python(xml, "diverged");
  if (!tree) return;
  const nlohmann::json& suite = (*tree)["suites"][0];
  CHECK(suite["attrib"]["tests"] == "1");
  CHECK(suite["attrib"]["failures"] == "1");
  const nlohmann::json& c = suite["cases"][0];
  CHECK(c["attrib"]["name"] == "run completes");
  CHECK(c["failure"]["attrib"]["message"] ==
        "the run diverged at t = 0.5 s: non-finite torque from ComputedTorque");
  CHECK(c["failure"]["attrib"]["type"] == "diverged");
}

TEST_CASE("junit_xml escapes every string", "[metrics]") {
  const std::string nasty = "a<script>&\"'b";
  const std::string message = "line 1 <b>&amp;</b>\n\tline \"2\" 'x'";
  const std::vector<report::ThresholdResult> results = {
      result("endpoint.final_error", 1e-4, false, message)};
  const std::string xml =
      report::junit_xml(nasty, results, report::Divergence{1.0, nasty + "\r\n]]>"});
  CHECK(xml.find("<script>") == std::string::npos);
  // The escaping rules themselves: tests/report/escape_test.cpp.

  const auto tree = parse_with_python(xml, "escape");
  if (!tree) return;
  const nlohmann::json& suite = (*tree)["suites"][0];
  CHECK(suite["attrib"]["name"] == nasty);
  const nlohmann::json& cases = suite["cases"];
  REQUIRE(cases.size() == 2);
  CHECK(cases[0]["attrib"]["classname"] == nasty);
  CHECK(cases[0]["failure"]["attrib"]["message"] ==
        "the run diverged at t = 1 s: " + nasty + "\r\n]]>");
  CHECK(cases[1]["failure"]["attrib"]["message"] == message);
  CHECK_THAT(cases[1]["failure"]["text"].get<std::string>(), Catch::StartsWith(message));

  // Invalid bytes in the input still give a document that parses.
  const std::string bad = report::junit_xml("s\x01\xFF", {}, report::Divergence{0, "\x02"});
  const auto bad_tree = parse_with_python(bad, "bytes");
  REQUIRE(bad_tree);
  CHECK((*bad_tree)["suites"][0]["attrib"]["name"] == "s\uFFFD\uFFFD");
}

TEST_CASE("junit_document: one suite per run, each with its own classname, counts summed",
          "[metrics][junit]") {
  const std::vector<report::ThresholdResult> failing = {result(
      "endpoint.final_error", 1e-4, false, "endpoint.final_error = 0.01 exceeds the bound 0.0001")};
  report::JunitSuite a = report::junit_suite("reach", failing, std::nullopt, 0.25);
  a.name = "reach-pd";
  a.classname = "reach.pd";
  report::JunitSuite b =
      report::junit_suite("pin", {}, report::Divergence{2.0, "joint 2 is pinned", "pinned"}, 0.5);
  b.classname = "pin.ct";
  const std::string xml = report::junit_document({a, b});
  const auto tree = parse_with_python(xml, "combined");
  if (!tree) return;
  const nlohmann::json& t = *tree;
  CHECK(t["attrib"]["tests"] == "3");
  CHECK(t["attrib"]["failures"] == "2");
  CHECK(t["attrib"]["time"] == "0.75");
  REQUIRE(t["suites"].size() == 2);
  CHECK(t["suites"][0]["attrib"]["name"] == "reach-pd");
  for (const nlohmann::json& c : t["suites"][0]["cases"])
    CHECK(c["attrib"]["classname"] == "reach.pd");
  CHECK(t["suites"][0]["cases"][1]["attrib"]["name"] == "endpoint.final_error");
  const nlohmann::json& pinned = t["suites"][1]["cases"][0];
  CHECK(pinned["attrib"]["classname"] == "pin.ct");
  CHECK(pinned["failure"]["attrib"]["type"] == "pinned");
  CHECK(pinned["failure"]["attrib"]["message"] ==
        "the run ended pinned at t = 2 s: joint 2 is pinned");
}
