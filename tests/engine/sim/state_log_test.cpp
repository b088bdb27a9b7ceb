// The in-memory StateLog: channels, frames, views, equality (with and without the wall-clock
// channels) and decimation.
#include "engine/sim/state_log.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

using namespace skelarm;

namespace {

// q (2 wide) and a scalar s, with `frames` frames: q = (k, 10 k), s = −k at time 0.1 k.
StateLog small_log(int frames) {
  StateLog log;
  log.add_channel(ChannelInfo{.name = "q", .width = 2, .unit = "rad", .columns = {"j1", "j2"}});
  log.add_channel(ChannelInfo{.name = "s", .width = 0, .unit = "1"});
  for (int k = 0; k < frames; ++k) {
    log.begin_frame(0.1 * k);
    log.set(0, Eigen::Vector2d(k, 10.0 * k));
    log.set(1, -static_cast<double>(k));
  }
  return log;
}

}  // namespace

TEST_CASE("channels are fixed before the first frame and named uniquely", "[state_log]") {
  StateLog log;
  CHECK(log.add_channel(ChannelInfo{.name = "a"}) == 0);
  CHECK(log.add_channel(ChannelInfo{.name = "b", .width = 3}) == 1);
  CHECK_THROWS_WITH(log.add_channel(ChannelInfo{.name = "a"}), "StateLog: duplicate channel 'a'");
  CHECK_THROWS_WITH(log.add_channel(ChannelInfo{.name = "time"}),
                    "StateLog: invalid channel name 'time'");
  CHECK_THROWS_WITH(log.add_channel(ChannelInfo{.name = ""}), "StateLog: invalid channel name ''");
  CHECK_THROWS_WITH(log.add_channel(ChannelInfo{.name = "w", .width = -1}),
                    "StateLog: channel 'w' width < 0");
  CHECK_THROWS_WITH(log.add_channel(ChannelInfo{.name = "c", .width = 2, .columns = {"x"}}),
                    "StateLog: channel 'c' has 1 column names for width 2");
  log.begin_frame(0.0);
  CHECK_THROWS_WITH(
      log.add_channel(ChannelInfo{.name = "late"}),
      "StateLog: channel 'late' added after the first frame; channels are fixed by then");
  CHECK(joint_columns(3) == std::vector<std::string>{"j1", "j2", "j3"});
}

TEST_CASE("frames start at zero and hold what was set", "[state_log]") {
  StateLog log = small_log(3);
  REQUIRE(log.frames() == 3);
  CHECK(log.time() == std::vector<double>{0.0, 0.1, 0.2});
  CHECK(log.at(0, 2) == Eigen::Vector2d(2, 20));
  CHECK(log.at(1, 1)[0] == -1.0);
  log.begin_frame(0.3);
  CHECK(log.at(0, 3) == Eigen::Vector2d::Zero());
  // data() is the whole channel, frames × width, row-major like raw().
  CHECK(log.data(0).rows() == 4);
  CHECK(log.data(0)(2, 1) == 20.0);
  CHECK(log.raw(0)[5] == 20.0);
}

TEST_CASE("channels are found by name", "[state_log]") {
  const StateLog log = small_log(1);
  CHECK(log.find("s") == 1);
  CHECK(log.find("nope") == -1);
  CHECK(log.index("q") == 0);
  CHECK_THROWS_WITH(log.index("nope"), "StateLog: no channel 'nope' (channels: q, s)");
  CHECK_THROWS_WITH(StateLog().index("q"), "StateLog: no channel 'q' (channels: none)");
  CHECK(log.info(0).columns == std::vector<std::string>{"j1", "j2"});
}

TEST_CASE("readers replace time and channel data whole", "[state_log]") {
  StateLog log = small_log(2);
  log.set_time({0.0, 1.0, 2.0});
  CHECK(log.frames() == 3);
  CHECK_THROWS_WITH(log.set_raw(0, {1, 2, 3}), "StateLog: channel 'q' needs 6 values, got 3");
  log.set_raw(0, {1, 2, 3, 4, 5, 6});
  log.set_raw(1, {7, 8, 9});
  CHECK(log.at(0, 1) == Eigen::Vector2d(3, 4));
  CHECK(log.at(1, 2)[0] == 9.0);
}

TEST_CASE("logs compare equal on everything, metadata included", "[state_log]") {
  const StateLog a = small_log(3);
  StateLog b = small_log(3);
  CHECK(a == b);
  b.producer = "other";
  CHECK_FALSE(a == b);
  b = small_log(3);
  b.extra["run"]["seed"] = 1;
  CHECK_FALSE(a == b);
  b = small_log(3);
  b.set_raw(1, {0, -1, -2.5});
  CHECK_FALSE(a == b);
}

TEST_CASE("timing channels are left out of determinism comparisons", "[state_log][determinism]") {
  CHECK(StateLog::is_timing_channel("mpc_solve_time"));
  CHECK_FALSE(StateLog::is_timing_channel("mpc_cost"));
  CHECK_FALSE(StateLog::is_timing_channel("q"));
  for (const std::string& name : StateLog::timing_channels())
    CHECK(StateLog::is_timing_channel(name));

  auto timed_log = [](double solve_time, double cost) {
    StateLog log;
    log.add_channel(ChannelInfo{.name = "mpc_solve_time", .unit = "s"});
    log.add_channel(ChannelInfo{.name = "mpc_cost"});
    log.begin_frame(0.0);
    log.set(0, solve_time);
    log.set(1, cost);
    return log;
  };
  const StateLog a = timed_log(0.001, 5.0);
  CHECK(a.equal_except_timing(timed_log(0.002, 5.0)));
  CHECK_FALSE(a == timed_log(0.002, 5.0));
  CHECK_FALSE(a.equal_except_timing(timed_log(0.001, 5.5)));
  StateLog other_producer = timed_log(0.001, 5.0);
  other_producer.producer = "x";
  CHECK_FALSE(a.equal_except_timing(other_producer));
}

TEST_CASE("decimate keeps every stride-th frame, the last, and chosen channels",
          "[state_log][decimate]") {
  StateLog log = small_log(7);
  log.producer = "p";
  const StateLog d = decimate(log, 3);
  CHECK(d.time() == std::vector<double>{log.time()[0], log.time()[3], log.time()[6]});
  CHECK(d.at(0, 1) == Eigen::Vector2d(3, 30));
  CHECK(d.producer == "p");
  const StateLog odd = decimate(log, 4, {"s"});
  CHECK(odd.frames() == 3);  // frames 0, 4 and the last, 6
  CHECK(odd.channels().size() == 1);
  CHECK(odd.at(0, 2)[0] == -6.0);
  CHECK(decimate(log, 1) == log);
  CHECK_THROWS_WITH(decimate(log, 0), "decimate: stride must be >= 1, got 0");
  CHECK_THROWS_WITH(decimate(log, 2, {"x"}), "StateLog: no channel 'x' (channels: q, s)");
}
