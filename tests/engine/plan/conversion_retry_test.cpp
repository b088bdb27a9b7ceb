// The IK joint reference counts the samples whose IK was retried after a stop at a joint limit
// (IkReferenceHealth::retried, the ik.retried metric), and a retried sample still converges.
#include <catch2/catch.hpp>

#include "engine/model/ik.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/trajectory.hpp"

namespace skelarm {

TEST_CASE("IK conversion counts the retried samples", "[conversion][ik]") {
  // Links of 1 m and 0.8 m with ±180° joints. A constant target (−1, −1) m from q_start
  // (−3, −3) rad: the first sample's first attempt stalls at the elbow's −180° stop and the
  // wrapped seed reaches it; every later sample starts from that answer and converges at once.
  const ArmModel arm(0.0, {Link{.length = 1.0}, Link{.length = 0.8}});
  const Eigen::Vector2d target(-1.0, -1.0);
  const PointToPointTaskReference task(target, target, 1.0, Schedule::linear);
  const Eigen::Vector2d q_start(-3.0, -3.0);

  const IkJointReference retried = ik_joint_reference(arm, task, q_start, 1.0, 0.1);
  CHECK(retried.health.samples == 11);
  CHECK(retried.health.retried == 1);
  CHECK(retried.health.not_converged == 0);
  CHECK(retried.health.max_residual <= IkOptions{}.position_tolerance);

  IkOptions single;
  single.retry_at_limits = false;
  const IkJointReference once = ik_joint_reference(arm, task, q_start, 1.0, 0.1, single);
  CHECK(once.health.retried == 0);
  CHECK(once.health.not_converged == 11);  // every sample stays at the stop
}

}  // namespace skelarm
