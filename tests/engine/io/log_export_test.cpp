// Tests of engine/io/log_export.cpp: CSV and JSON of a tiny log against hand-written text,
// including the non-finite values and names that need quoting.

#include "engine/io/log_export.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace {

using skelarm::ChannelInfo;
using skelarm::StateLog;

/// Two frames: a 2-wide channel with column names, a scalar channel and a 2-wide channel
/// without column names.
StateLog tiny_log() {
  StateLog log;
  log.producer = "test \"producer\"";
  log.created_at = "2026-01-02T03:04:05Z";
  const int q = log.add_channel(ChannelInfo{
      .name = "q", .width = 2, .unit = "rad", .label = "angle", .columns = {"j1", "j2"}});
  const int e = log.add_channel(
      ChannelInfo{.name = "energy", .width = 0, .unit = "J", .label = "", .columns = {}});
  const int f = log.add_channel(
      ChannelInfo{.name = "f,x", .width = 2, .unit = "N", .label = "", .columns = {}});
  log.begin_frame(0.0);
  log.set(q, Eigen::Vector2d(0.1, -2.5));
  log.set(e, 1e-9);
  log.set(f, Eigen::Vector2d(1.0, 0.0));
  log.begin_frame(0.002);
  log.set(q, Eigen::Vector2d(0.30000000000000004, 3.0));
  log.set(e, 12.0);
  log.set(f, Eigen::Vector2d(-0.0, 1e300));
  return log;
}

StateLog with_non_finite() {
  StateLog log;
  const int x =
      log.add_channel(ChannelInfo{.name = "x", .width = 0, .unit = "", .label = "", .columns = {}});
  const int v = log.add_channel(
      ChannelInfo{.name = "v", .width = 2, .unit = "", .label = "", .columns = {"a", "b"}});
  log.begin_frame(0.0);
  log.set(x, std::numeric_limits<double>::quiet_NaN());
  log.set(v, Eigen::Vector2d(std::numeric_limits<double>::infinity(), 1.0));
  log.begin_frame(0.5);
  log.set(x, 2.0);
  log.set(v, Eigen::Vector2d(0.5, -std::numeric_limits<double>::infinity()));
  return log;
}

std::string csv(const StateLog& log) {
  std::ostringstream out;
  skelarm::io::export_csv(log, out);
  return out.str();
}

std::string json(const StateLog& log) {
  std::ostringstream out;
  skelarm::io::export_json(log, out);
  return out.str();
}

}  // namespace

TEST_CASE("export_csv: header of column names, one exact row per frame", "[io][export]") {
  CHECK(csv(tiny_log()) ==
        "time,q.j1,q.j2,energy,\"f,x.1\",\"f,x.2\"\n"
        "0,0.1,-2.5,1e-09,1,0\n"
        "0.002,0.30000000000000004,3,12,-0,1e+300\n");
}

TEST_CASE("export_csv: non-finite values as nan, inf, -inf", "[io][export]") {
  CHECK(csv(with_non_finite()) ==
        "time,x,v.a,v.b\n"
        "0,nan,inf,1\n"
        "0.5,2,0.5,-inf\n");
}

TEST_CASE("export_csv: a log without frames is its header", "[io][export]") {
  StateLog log;
  log.add_channel(ChannelInfo{.name = "q", .width = 1, .unit = "", .label = "", .columns = {}});
  CHECK(csv(log) == "time,q.1\n");
}

TEST_CASE("export_json: every field, exact numbers, escaped strings", "[io][export]") {
  CHECK(json(tiny_log()) == R"({
  "schema_version": 1,
  "producer": "test \"producer\"",
  "created_at": "2026-01-02T03:04:05Z",
  "frames": 2,
  "time": [0, 0.002],
  "channels": {
    "q": {"unit": "rad", "label": "angle", "columns": ["q.j1", "q.j2"], "data": [[0.1, -2.5], [0.30000000000000004, 3]]},
    "energy": {"unit": "J", "label": "", "columns": ["energy"], "data": [1e-09, 12]},
    "f,x": {"unit": "N", "label": "", "columns": ["f,x.1", "f,x.2"], "data": [[1, 0], [-0, 1e+300]]}
  },
  "non_finite": 0
}
)");
}

TEST_CASE("export_json: non-finite values are null and counted", "[io][export]") {
  CHECK(json(with_non_finite()) == R"({
  "schema_version": 1,
  "producer": "",
  "created_at": "",
  "frames": 2,
  "time": [0, 0.5],
  "channels": {
    "x": {"unit": "", "label": "", "columns": ["x"], "data": [null, 2]},
    "v": {"unit": "", "label": "", "columns": ["v.a", "v.b"], "data": [[null, 1], [0.5, null]]}
  },
  "non_finite": 3
}
)");
}

TEST_CASE("export_csv: a name that would start a spreadsheet formula is text, numbers stay numbers",
          "[io][export]") {
  StateLog log;
  const int eq = log.add_channel(
      ChannelInfo{.name = "=HYPERLINK(\"x\")", .width = 0, .unit = "", .label = "", .columns = {}});
  const int v = log.add_channel(
      ChannelInfo{.name = "v", .width = 2, .unit = "", .label = "", .columns = {"a", "b"}});
  const int at = log.add_channel(
      ChannelInfo{.name = "@sum", .width = 0, .unit = "", .label = "", .columns = {}});
  const int plus = log.add_channel(
      ChannelInfo{.name = "+1", .width = 0, .unit = "", .label = "", .columns = {}});
  const int minus = log.add_channel(
      ChannelInfo{.name = "-2", .width = 0, .unit = "", .label = "", .columns = {}});
  const int tab = log.add_channel(
      ChannelInfo{.name = "\tcmd", .width = 0, .unit = "", .label = "", .columns = {}});
  const int cr = log.add_channel(
      ChannelInfo{.name = "\rcmd", .width = 0, .unit = "", .label = "", .columns = {}});
  log.begin_frame(0.0);
  log.set(eq, -0.5);
  log.set(v, Eigen::Vector2d(-1.25, 2.0));
  log.set(at, -3.0);
  log.set(plus, 4.0);
  log.set(minus, -5.0);
  log.set(tab, 6.0);
  log.set(cr, 7.0);
  CHECK(csv(log) ==
        "time,\"'=HYPERLINK(\"\"x\"\")\",v.a,v.b,\"'@sum\",\"'+1\",\"'-2\",\"'\tcmd\",\"'\rcmd\"\n"
        "0,-0.5,-1.25,2,-3,4,-5,6,7\n");
}
