#include "engine/plan/curves.hpp"
#include "engine/base/text.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace skelarm {
namespace {

constexpr std::array<std::pair<std::string_view, CurveType>, 5> kCurves{{
    {"circle", CurveType::circle},
    {"ellipse", CurveType::ellipse},
    {"lemniscate", CurveType::lemniscate},
    {"vertical_lemniscate", CurveType::vertical_lemniscate},
    {"rose", CurveType::rose},
}};

void require_positive(const CurveParams& params, const char* name, double value) {
  if (std::isfinite(value) && value > 0) return;
  throw std::invalid_argument(std::string(to_string(params.type)) + ": " + name +
                              " must be finite and > 0, got " + format_number(value));
}

}  // namespace

CurveType parse_curve_type(std::string_view name) {
  for (const auto& [key, value] : kCurves)
    if (key == name) return value;
  std::string valid;
  for (const auto& [key, value] : kCurves) {
    if (!valid.empty()) valid += ", ";
    valid += key;
  }
  throw std::invalid_argument("curve: expected one of " + valid + ", got \"" + std::string(name) +
                              "\"");
}

std::string_view to_string(CurveType type) {
  for (const auto& [key, value] : kCurves)
    if (value == type) return key;
  return "unknown";
}

CurveParams default_curve_params(CurveType type) {
  CurveParams p;
  p.type = type;
  switch (type) {
    case CurveType::circle:
      p.radius = 1.0;
      break;
    case CurveType::ellipse:
      p.a = 1.0;
      p.b = 0.5;
      break;
    case CurveType::lemniscate:
      p.a = 1.0;
      break;
    case CurveType::vertical_lemniscate:
      p.a = 0.5;
      p.b = 1.0;
      break;
    case CurveType::rose:
      p.a = 1.0;
      p.k = 3.0;
      break;
  }
  return p;
}

std::string to_string(const CurveParams& params) {
  return std::string(to_string(params.type)) + "{center (" + format_number(params.center.x()) +
         ", " + format_number(params.center.y()) + "), radius " + format_number(params.radius) +
         ", a " + format_number(params.a) + ", b " + format_number(params.b) + ", phase " +
         format_number(params.phase) + ", k " + format_number(params.k) + ", period " +
         format_number(params.period) + "}";
}

PeriodicCurve::PeriodicCurve(const CurveParams& params) : params_(params) {
  const std::string who(to_string(params_.type));
  if (who == "unknown")
    throw std::invalid_argument("curve: unknown curve type value " +
                                std::to_string(static_cast<int>(params_.type)));
  require_positive(params_, "period", params_.period);
  if (!params_.center.allFinite())
    throw std::invalid_argument(who + ": center must be finite, got (" +
                                format_number(params_.center.x()) + ", " +
                                format_number(params_.center.y()) + ")");
  switch (params_.type) {
    case CurveType::circle:
      require_positive(params_, "radius", params_.radius);
      break;
    case CurveType::ellipse:
      require_positive(params_, "a", params_.a);
      require_positive(params_, "b", params_.b);
      break;
    case CurveType::lemniscate:
      require_positive(params_, "a", params_.a);
      break;
    case CurveType::vertical_lemniscate:
      require_positive(params_, "a", params_.a);
      require_positive(params_, "b", params_.b);
      break;
    case CurveType::rose:
      require_positive(params_, "a", params_.a);
      if (!(std::isfinite(params_.k) && params_.k >= 1 && std::floor(params_.k) == params_.k))
        throw std::invalid_argument(who + ": k must be a positive integer, got " +
                                    format_number(params_.k));
      break;
  }
  if ((params_.type == CurveType::circle || params_.type == CurveType::ellipse) &&
      !std::isfinite(params_.phase))
    throw std::invalid_argument(who + ": phase must be finite, got " +
                                format_number(params_.phase));
  omega_ = 2.0 * std::numbers::pi / params_.period;
}

TaskSample PeriodicCurve::sample(double t) const {
  const CurveParams& q = params_;
  const double w = omega_;
  const double theta = 2.0 * std::numbers::pi * t / q.period;
  // Derivatives are first taken in θ (x', x''), then dp/dt = ω p', d²p/dt² = ω² p''.
  Eigen::Vector2d p, d1, d2;
  switch (q.type) {
    case CurveType::circle:
    case CurveType::ellipse: {
      const double rx = q.type == CurveType::circle ? q.radius : q.a;
      const double ry = q.type == CurveType::circle ? q.radius : q.b;
      const double c = std::cos(theta + q.phase), s = std::sin(theta + q.phase);
      p = {rx * c, ry * s};
      d1 = {-rx * s, ry * c};
      d2 = {-rx * c, -ry * s};
      break;
    }
    case CurveType::lemniscate: {
      // x = a c/D, y = a s c/D with D = 1 + s²; using c² = 1 − s²:
      // x' = −a s (3 − s²)/D², y' = a (1 − 3s²)/D²,
      // x'' = −a c (3 − 12s² + s⁴)/D³, y'' = −2a s c (5 − 3s²)/D³
      const double s = std::sin(theta), c = std::cos(theta);
      const double s2 = s * s;
      const double d = 1.0 + s2;
      p = {q.a * c / d, q.a * s * c / d};
      d1 = {-q.a * s * (3.0 - s2) / (d * d), q.a * (1.0 - 3.0 * s2) / (d * d)};
      d2 = {-q.a * c * (3.0 - 12.0 * s2 + s2 * s2) / (d * d * d),
            -2.0 * q.a * s * c * (5.0 - 3.0 * s2) / (d * d * d)};
      break;
    }
    case CurveType::vertical_lemniscate: {
      // x = a s c = (a/2) sin 2θ: x' = a cos 2θ, x'' = −2a sin 2θ; y = b c: y' = −b s, y'' = −b c
      const double s = std::sin(theta), c = std::cos(theta);
      p = {q.a * s * c, q.b * c};
      d1 = {q.a * std::cos(2.0 * theta), -q.b * s};
      d2 = {-2.0 * q.a * std::sin(2.0 * theta), -q.b * c};
      break;
    }
    case CurveType::rose: {
      // ρ = a cos kθ, p = ρ (c, s): p' = ρ'(c, s) + ρ(−s, c), p'' = ρ''(c, s) + 2ρ'(−s, c) − ρ(c,
      // s)
      const double s = std::sin(theta), c = std::cos(theta);
      const double rho = q.a * std::cos(q.k * theta);
      const double rho1 = -q.a * q.k * std::sin(q.k * theta);
      const double rho2 = -q.k * q.k * rho;
      p = {rho * c, rho * s};
      d1 = {rho1 * c - rho * s, rho1 * s + rho * c};
      d2 = {rho2 * c - 2.0 * rho1 * s - rho * c, rho2 * s + 2.0 * rho1 * c - rho * s};
      break;
    }
  }
  TaskSample out;
  out.p = q.center + p;
  out.dp = w * d1;
  out.ddp = (w * w) * d2;
  return out;
}

}  // namespace skelarm
