// Conformance of the five endpoint (reaching) controllers with the reference implementation:
// each reaching case of ../shared/reference/reaching (a scenario TOML and the .sklog.npz the
// Python implementation wrote for it) is loaded, built and simulated as `skelarm run` does,
// and compared frame by frame with the Python log: `time` exactly in length (and to 1e-12 in
// value), q, dq, tau and the controller's channels (endpoint, equilibrium, stiffness /
// apparent_initial) to 1e-9 absolute. No looser bound is needed: the engine-level comparison
// (docs/notes/reaching-conformance) found at most 2e-12 (tau of the stiff 4-DoF spring-damper).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "support/common.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skelarm;

struct ReachingCase {
  const char* name;                         ///< file stem under reference/reaching
  const char* producer;                     ///< the reference log's producer
  std::vector<std::string> extra_channels;  ///< the controller's channels besides q, dq, tau
};

const std::vector<ReachingCase>& cases() {
  static const std::vector<ReachingCase> all = {
      {"reach4__virtual_spring_damper", "VirtualSpringDamper", {"endpoint", "equilibrium"}},
      {"reach4__time_varying_stiffness",
       "TimeVaryingStiffness",
       {"endpoint", "equilibrium", "stiffness"}},
      {"reach4__online_shaping", "OnlineReferenceShaping", {"endpoint", "equilibrium"}},
      {"reach4__position_dependent_shaping",
       "PositionDependentShaping",
       {"endpoint", "equilibrium"}},
      {"reach4__adaptive_shaping",
       "AdaptiveReferenceShaping",
       {"endpoint", "equilibrium", "apparent_initial"}},
      {"reach2__virtual_spring_damper__c_joint-2",
       "VirtualSpringDamper",
       {"endpoint", "equilibrium"}},
      {"reach2__time_varying_stiffness__k0-100",
       "TimeVaryingStiffness",
       {"endpoint", "equilibrium", "stiffness"}},
  };
  return all;
}

/// The largest |ours − theirs| over every frame and column of channel `name`.
double max_difference(const StateLog& ours, const StateLog& theirs, const std::string& name) {
  const int a = ours.index(name), b = theirs.index(name);
  REQUIRE(std::max(ours.info(a).width, 1) == std::max(theirs.info(b).width, 1));
  const std::vector<double>& x = ours.raw(a);
  const std::vector<double>& y = theirs.raw(b);
  REQUIRE(x.size() == y.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    REQUIRE(std::isfinite(x[i]));
    worst = std::max(worst, std::abs(x[i] - y[i]));
  }
  return worst;
}

}  // namespace

TEST_CASE("reaching controllers reproduce the reference implementation's logs",
          "[io][conformance][reaching]") {
  const fs::path dir = test::reference_path("reaching");
  for (const ReachingCase& c : cases()) {
    const fs::path toml = dir / (std::string(c.name) + ".toml");
    const fs::path npz = dir / (std::string(c.name) + ".sklog.npz");
    if (!fs::exists(toml) || !fs::exists(npz)) {
      SKELARM_SKIP("reference case " << npz.string() << " not found: conformance test skipped");
      return;
    }
    INFO("case " << c.name);
    const StateLog theirs = io::read_state_log(npz);
    const ControlledRun run = run_scenario(io::load_scenario(toml));
    const StateLog& ours = run.log;
    REQUIRE(run.status == RunStatus::ok);
    CHECK(ours.producer == c.producer);
    CHECK(theirs.producer == c.producer);
    REQUIRE(ours.frames() == theirs.frames());
    double time_error = 0.0;
    for (std::size_t k = 0; k < ours.frames(); ++k)
      time_error = std::max(time_error, std::abs(ours.time()[k] - theirs.time()[k]));
    CHECK(time_error <= 1e-12);
    std::vector<std::string> compared = {"q", "dq", "tau"};
    compared.insert(compared.end(), c.extra_channels.begin(), c.extra_channels.end());
    for (const std::string& name : compared) {
      INFO("channel " << name);
      CHECK(max_difference(ours, theirs, name) <= 1e-9);
    }
    // The log has exactly the reference's controller channels, and no joint reference.
    CHECK(ours.find("q_ref") < 0);
    for (const char* other : {"stiffness", "apparent_initial"})
      if (std::find(c.extra_channels.begin(), c.extra_channels.end(), other) ==
          c.extra_channels.end())
        CHECK(ours.find(other) < 0);
  }
}
