#pragma once
/// @file Planar N-link arm model: immutable geometry and inertia, validated at construction.

#include <Eigen/Core>
#include <numbers>
#include <string>
#include <vector>

namespace skelarm {

/// One movable link, base to tip. SI units, angles in radians.
struct Link {
  double length{1.0};   ///< m, > 0
  double mass{1.0};     ///< kg, >= 0
  double inertia{0.0};  ///< kg·m² about the COM, >= 0
  Eigen::Vector2d com{
      Eigen::Vector2d::Zero()};     ///< COM offset from the link's joint, link frame (m)
  double q_min{-std::numbers::pi};  ///< joint lower limit (rad)
  double q_max{std::numbers::pi};   ///< joint upper limit (rad)

  bool operator==(const Link&) const = default;
};

/// An immutable planar arm: joint 1 sits at (base_length, 0); joint angles are relative.
class ArmModel {
 public:
  /// Throws std::invalid_argument naming the link and the value when a parameter is invalid.
  ArmModel(double base_length, std::vector<Link> links,
           const Eigen::Vector2d& gravity = Eigen::Vector2d::Zero());

  /// Number of joints (= movable links).
  int dof() const { return static_cast<int>(links_.size()); }
  double base_length() const { return base_length_; }
  const std::vector<Link>& links() const { return links_; }
  const Link& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  /// Gravity acceleration in the plane of motion (m/s²); zero by default.
  const Eigen::Vector2d& gravity() const { return gravity_; }
  const Eigen::VectorXd& q_min() const { return q_min_; }
  const Eigen::VectorXd& q_max() const { return q_max_; }
  /// Sum of the link lengths (m): the farthest the endpoint gets from joint 1.
  double reach() const;

  /// The same arm under another gravity vector.
  ArmModel with_gravity(const Eigen::Vector2d& gravity) const;
  /// The same arm with every mass and inertia scaled (model-error studies).
  ArmModel scaled(double mass_scale, double inertia_scale) const;

  bool operator==(const ArmModel& other) const;

 private:
  double base_length_;
  std::vector<Link> links_;
  Eigen::Vector2d gravity_;
  Eigen::VectorXd q_min_;
  Eigen::VectorXd q_max_;
};

/// Full-precision description, for test failure messages.
std::string to_string(const ArmModel& model);

/// The 2-link arm of the reference implementation's `simple_robot` and `reach` scenarios.
ArmModel default_two_link_arm();

/// Throws std::invalid_argument("<what> has <got> values but the arm has <n> joints") on mismatch.
void check_size(const char* what, Eigen::Index got, int expected);

}  // namespace skelarm
