// skelarm's IK beside Orocos KDL's ChainIkSolverPos_LMA on the issue-13 cases (random reachable
// targets of random 2–7-link arms from random start poses). Both success counts are printed;
// skelarm must reach every target. Without KDL (liborocos-kdl-dev) the test is skipped.

#include <catch2/catch.hpp>
#include <iostream>

#include "engine/model/ik.hpp"
#include "ik_stop_cases.hpp"
#include "support/skip.hpp"

#ifdef SKELARM_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#endif

namespace skelarm {
namespace {

#ifdef SKELARM_HAVE_KDL
// The planar arm as a KDL chain: a fixed segment to joint 1 at (base_length, 0), then per link a
// rotation about z followed by the link along its x axis; the tip frame is the endpoint.
KDL::Chain kdl_chain(const ArmModel& arm) {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                KDL::Frame(KDL::Vector(arm.base_length(), 0.0, 0.0))));
  for (const Link& link : arm.links())
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(KDL::Vector(link.length, 0, 0))));
  return chain;
}

// Whether KDL's LMA (position weighted, orientation free) reaches `target` within `tolerance`.
bool kdl_reaches(const test::IkStopCase& k, double tolerance) {
  const KDL::Chain chain = kdl_chain(k.arm);
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;
  // E = |Δp|² after weighting: tolerance² asks for the same |Δp| as skelarm.
  KDL::ChainIkSolverPos_LMA solver(chain, weights, tolerance * tolerance, 500);
  const unsigned n = chain.getNrOfJoints();
  KDL::JntArray q_init(n), q_out(n);
  for (unsigned i = 0; i < n; ++i)
    q_init(i) = k.q_start[static_cast<Eigen::Index>(i)];
  const KDL::Frame goal(KDL::Vector(k.target.x(), k.target.y(), 0.0));
  if (solver.CartToJnt(q_init, goal, q_out) < 0) return false;
  // Judge by our forward kinematics of KDL's answer (limits ignored: LMA has none).
  Eigen::VectorXd q(n);
  for (unsigned i = 0; i < n; ++i)
    q[static_cast<Eigen::Index>(i)] = q_out(i);
  return (endpoint_position(k.arm, q) - k.target).norm() <= tolerance;
}
#endif

}  // namespace

// Sanitizer builds do not link KDL (tests/CMakeLists.txt), and have no such test case.
#ifndef __SANITIZE_ADDRESS__
TEST_CASE("IK beside KDL's ChainIkSolverPos_LMA on the stop cases", "[ik][kdl]") {
#ifndef SKELARM_HAVE_KDL
  SKELARM_SKIP("Orocos KDL (liborocos-kdl-dev) was not found when configuring");
  return;
#else
  const std::vector<test::IkStopCase> cases = test::ik_stop_cases();
  const IkOptions options;
  int skelarm_successes = 0, kdl_successes = 0;
  for (const test::IkStopCase& k : cases) {
    skelarm_successes += solve_ik(k.arm, k.target, k.q_start, options).success ? 1 : 0;
    kdl_successes += kdl_reaches(k, options.position_tolerance) ? 1 : 0;
  }
  std::cout << "IK stop cases: skelarm " << skelarm_successes << "/" << cases.size() << ", KDL LMA "
            << kdl_successes << "/" << cases.size() << "\n";
  CHECK(kdl_successes >= 1);  // the comparison ran (a broken chain would reach nothing)
  CHECK(skelarm_successes >= kdl_successes);
  REQUIRE(skelarm_successes == static_cast<int>(cases.size()));
#endif
}
#endif  // __SANITIZE_ADDRESS__

}  // namespace skelarm
