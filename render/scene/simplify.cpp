#include "render/scene/simplify.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace skelarm::render {

namespace {

/// Distance from `p` to the segment a–b (to a itself when a and b coincide).
double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  double u = 0.0;
  if (length2 > 0.0) u = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length2, 0.0, 1.0);
  return std::hypot(p.x - (a.x + u * dx), p.y - (a.y + u * dy));
}

/// The point strictly between `first` and `last` farthest from their segment, and its distance
/// (first, 0 when there is none).
std::pair<std::size_t, double> farthest_between(std::span<const Vec2> points, std::size_t first,
                                                std::size_t last) {
  std::pair<std::size_t, double> far{first, 0.0};
  for (std::size_t i = first + 1; i < last; ++i) {
    const double d = distance_to_segment(points[i], points[first], points[last]);
    if (d > far.second) far = {i, d};
  }
  return far;
}

}  // namespace

std::vector<std::size_t> simplified_indices(std::span<const Vec2> points, double tolerance) {
  std::vector<std::size_t> all(points.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (points.size() < 3 || !(tolerance > 0.0)) return all;
  for (const Vec2& p : points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return all;
  std::vector<char> keep(points.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> spans{{0, points.size() - 1}};
  while (!spans.empty()) {
    const auto [first, last] = spans.back();
    spans.pop_back();
    const auto [at, distance] = farthest_between(points, first, last);
    if (!(distance > tolerance)) continue;
    keep[at] = 1;
    spans.push_back({first, at});
    spans.push_back({at, last});
  }
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) kept.push_back(i);
  return kept;
}

}  // namespace skelarm::render
