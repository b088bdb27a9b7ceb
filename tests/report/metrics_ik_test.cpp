// The IK health of a converted reference in the metrics: ik.samples, ik.not_converged,
// ik.max_residual and ik.retried (samples whose IK was retried after a stop at a joint limit).
#include <catch2/catch.hpp>

#include "engine/sim/state_log.hpp"
#include "report/metric_catalogue.hpp"
#include "report/metrics.hpp"
#include "report/metrics_json.hpp"
#include "test_support.hpp"

using namespace skelarm;

TEST_CASE("the IK health reaches the ik metrics and metrics.json", "[metrics][ik]") {
  const ArmModel arm = default_two_link_arm();
  StateLog log;
  const int q = log.add_channel({"q", 2, "rad", "", joint_columns(2)});
  for (int k = 0; k < 3; ++k) {
    log.begin_frame(0.01 * k);
    log.set(q, Eigen::Vector2d(0.3, 0.9));
  }
  report::MetricsInput in{.log = log, .arm = arm};
  in.ik = IkReferenceHealth{.samples = 7, .not_converged = 1, .max_residual = 2e-6, .retried = 3};
  in.context.created_at = "2026-01-01T00:00:00+00:00";
  const report::Metrics m = report::compute_metrics(in);
  CHECK(m.ik.samples == 7);
  CHECK(m.ik.not_converged == 1);
  CHECK(m.ik.retried == 3);
  const auto value = report::metric_value(m, "ik.retried");
  REQUIRE(value.has_value());
  CHECK(std::get<double>(*value) == 3.0);
  const auto j = report::to_json(m, {});
  CHECK(j["ik"]["retried"] == 3);
  CHECK(j["ik"]["not_converged"] == 1);
}
