#pragma once
/// @file Unit conversions used at the edges (scenario files give angles in degrees).

#include <numbers>

namespace skelarm {

/// Degrees to radians exactly as numpy.deg2rad: deg · (π / 180).
constexpr double deg2rad(double deg) {
  return deg * (std::numbers::pi / 180.0);
}
/// Radians to degrees exactly as numpy.rad2deg: rad · (180 / π).
constexpr double rad2deg(double rad) {
  return rad * (180.0 / std::numbers::pi);
}

}  // namespace skelarm
