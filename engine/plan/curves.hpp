#pragma once
/// @file Periodic endpoint curves (circle, ellipse, lemniscates, rose) traced with phase
/// θ = 2πt/period, with analytic velocity and acceleration.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "engine/plan/reference.hpp"

namespace skelarm {

/// The shape of a periodic curve (c the centre, θ = 2πt/period, φ the phase).
enum class CurveType {
  circle,               ///< c + r (cos(θ+φ), sin(θ+φ))
  ellipse,              ///< c + (a cos(θ+φ), b sin(θ+φ))
  lemniscate,           ///< Bernoulli, horizontal: c + a/(1 + sin²θ) (cos θ, sin θ cos θ)
  vertical_lemniscate,  ///< c + (a sin θ cos θ, b cos θ)
  rose                  ///< c + a cos(kθ) (cos θ, sin θ), k a positive integer
};

/// The curve named `name` ("circle", "ellipse", "lemniscate", "vertical_lemniscate", "rose");
/// throws std::invalid_argument listing the valid names otherwise.
CurveType parse_curve_type(std::string_view name);
/// The scenario-file name of a curve type.
std::string_view to_string(CurveType type);

/// Parameters of a periodic curve. Each type reads only its own fields: circle (center, radius,
/// phase), ellipse (center, a, b, phase), lemniscate (center, a), vertical_lemniscate (center,
/// a, b), rose (center, a, k).
struct CurveParams {
  CurveType type{CurveType::circle};
  Eigen::Vector2d center{0.0, 0.0};  ///< c (m)
  double radius{1.0};                ///< circle radius r (m), > 0
  double a{1.0};                     ///< first size parameter (m), > 0
  double b{0.5};                     ///< second size parameter (m), > 0
  double phase{0.0};                 ///< φ (rad), circle and ellipse only
  double k{3.0};                     ///< rose petal parameter, a positive integer
  double period{2.0};                ///< s, > 0 (a scenario defaults it to the task duration)

  bool operator==(const CurveParams&) const = default;
};

/// The documented defaults of `type`: circle radius 1; ellipse a 1, b 0.5; lemniscate a 1;
/// vertical_lemniscate a 0.5, b 1; rose a 1, k 3; centre (0, 0), phase 0, period 2 s.
CurveParams default_curve_params(CurveType type);

/// Full-precision description, for test failure messages.
std::string to_string(const CurveParams& params);

/// A periodic endpoint reference p_r(t) with its analytic derivatives (m, m/s, m/s²). It keeps
/// moving for any t, including before 0 and after one period.
class PeriodicCurve final : public TaskReference {
 public:
  /// Throws std::invalid_argument when a parameter the type reads is invalid (period, radius, a,
  /// b not finite and > 0; rose k not a positive integer; centre or phase not finite).
  explicit PeriodicCurve(const CurveParams& params);
  TaskSample sample(double t) const override;
  const CurveParams& params() const { return params_; }

 private:
  CurveParams params_;
  double omega_;  ///< dθ/dt = 2π/period (rad/s)
};

}  // namespace skelarm
