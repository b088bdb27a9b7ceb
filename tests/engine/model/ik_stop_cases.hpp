#pragma once
/// @file The "IK gives up at a stop" cases of issue 13: random reachable targets of random
/// 2–7-link arms (joint limits ±180°) from random start poses, with a fixed seed.

#include <Eigen/Core>
#include <numbers>
#include <random>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/model/kinematics.hpp"
#include "support/common.hpp"

namespace skelarm::test {

/// One IK problem: an arm, a target it reaches at q_true, and a start pose.
struct IkStopCase {
  ArmModel arm;             ///< 2–7 links, limits [−π, π]
  Eigen::VectorXd q_true;   ///< a pose inside the limits whose endpoint is the target (rad)
  Eigen::VectorXd q_start;  ///< the seed (rad), uniform in the limits
  Eigen::Vector2d target;   ///< p(q_true) (m)
};

/// The 50 cases (the same on every run: a fixed seed).
inline std::vector<IkStopCase> ik_stop_cases() {
  constexpr int kCases = 50;
  std::mt19937_64 rng(13);
  std::uniform_int_distribution<int> links(2, 7);
  std::vector<IkStopCase> cases;
  for (int c = 0; c < kCases; ++c) {
    const int n = links(rng);
    ArmModel arm = random_arm(n, rng);
    Eigen::VectorXd q_true = random_vector(n, rng, -std::numbers::pi, std::numbers::pi);
    Eigen::VectorXd q_start = random_vector(n, rng, -std::numbers::pi, std::numbers::pi);
    const Eigen::Vector2d target = endpoint_position(arm, q_true);
    cases.push_back({.arm = std::move(arm),
                     .q_true = std::move(q_true),
                     .q_start = std::move(q_start),
                     .target = target});
  }
  return cases;
}

}  // namespace skelarm::test
