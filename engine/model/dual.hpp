#pragma once
/// @file Forward-mode dual numbers (a value and one directional derivative), usable as the
/// scalar of Eigen matrices, so the dynamics recursions can run on them unchanged.

#include <Eigen/Core>
#include <cmath>

namespace skelarm {

/// A number with one directional derivative (forward-mode AD). The value part follows exactly
/// the double arithmetic of the same expression.
struct Dual {
  double v{0};  ///< value
  double d{0};  ///< derivative along the seeded direction

  Dual() = default;
  /// A constant (zero derivative); implicit so that literals and model constants mix in.
  Dual(double value) : v(value) {}  // NOLINT(google-explicit-constructor)
  /// A value with its derivative.
  Dual(double value, double derivative) : v(value), d(derivative) {}

  /// In-place sum and difference, as Eigen's compound assignments use them.
  Dual& operator+=(const Dual& o) {
    v += o.v;
    d += o.d;
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    v -= o.v;
    d -= o.d;
    return *this;
  }
};

/// Arithmetic with the product rule; double operands are constants.
inline Dual operator+(const Dual& a, const Dual& b) {
  return {a.v + b.v, a.d + b.d};
}
inline Dual operator-(const Dual& a, const Dual& b) {
  return {a.v - b.v, a.d - b.d};
}
inline Dual operator-(const Dual& a) {
  return {-a.v, -a.d};
}
inline Dual operator*(const Dual& a, const Dual& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d};
}
inline Dual operator*(double a, const Dual& b) {
  return {a * b.v, a * b.d};
}
inline Dual operator*(const Dual& a, double b) {
  return {a.v * b, a.d * b};
}

/// cos and sin of a dual angle.
inline Dual cos(const Dual& a) {
  return {std::cos(a.v), -std::sin(a.v) * a.d};
}
inline Dual sin(const Dual& a) {
  return {std::sin(a.v), std::cos(a.v) * a.d};
}

}  // namespace skelarm

namespace Eigen {

/// Eigen's description of the dual scalar (a real type, ~3 flops per product).
template <>
struct NumTraits<skelarm::Dual> : GenericNumTraits<skelarm::Dual> {
  using Real = skelarm::Dual;
  using NonInteger = skelarm::Dual;
  using Nested = skelarm::Dual;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 2,
    MulCost = 3
  };
};

/// A double times a dual (model constants times dual vectors) stays a dual, without promoting
/// the double to a dual first.
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, skelarm::Dual, BinaryOp> {
  using ReturnType = skelarm::Dual;
};
/// A dual times a double stays a dual.
template <typename BinaryOp>
struct ScalarBinaryOpTraits<skelarm::Dual, double, BinaryOp> {
  using ReturnType = skelarm::Dual;
};

}  // namespace Eigen

namespace skelarm {

/// The unit vector (cos θ, sin θ) of a dual link angle, with one cos and one sin.
inline Eigen::Matrix<Dual, 2, 1> direction(const Dual& theta) {
  const double c = std::cos(theta.v), s = std::sin(theta.v);
  return {Dual(c, -s * theta.d), Dual(s, c * theta.d)};
}

}  // namespace skelarm
