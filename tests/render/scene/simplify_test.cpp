// simplified_indices (Douglas–Peucker): what it keeps, and that every point it drops lies
// within the tolerance of the kept line, on straight, smooth, noisy and degenerate polylines.

#include "render/scene/simplify.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

using namespace skelarm::render;

namespace {

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double u = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - a.x - u * dx, p.y - a.y - u * dy);
}

/// The largest distance of a point of `points` from the kept polyline's segment around it.
double worst_dropped(const std::vector<Vec2>& points, const std::vector<std::size_t>& kept) {
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < kept.size(); ++k)
    for (std::size_t i = kept[k] + 1; i < kept[k + 1]; ++i)
      worst = std::max(worst, segment_distance(points[i], points[kept[k]], points[kept[k + 1]]));
  return worst;
}

void check_shape(const std::vector<Vec2>& points, const std::vector<std::size_t>& kept) {
  REQUIRE(kept.size() >= 2);
  CHECK(kept.front() == 0);
  CHECK(kept.back() == points.size() - 1);
  CHECK(std::is_sorted(kept.begin(), kept.end()));
  CHECK(std::adjacent_find(kept.begin(), kept.end()) == kept.end());
}

}  // namespace

TEST_CASE("simplified_indices: a straight line keeps its two ends", "[scene][simplify]") {
  std::vector<Vec2> line;
  for (int i = 0; i <= 1000; ++i)
    line.push_back({0.5 * i, 100.0 + 0.25 * i});
  CHECK(simplified_indices(line, 0.05) == std::vector<std::size_t>{0, 1000});
  // A corner is kept, on either side of it only the ends.
  line.push_back({0.0, 600.0});
  CHECK(simplified_indices(line, 0.05) == std::vector<std::size_t>{0, 1000, 1001});
}

TEST_CASE("simplified_indices: every dropped point within the tolerance", "[scene][simplify]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<Vec2> smooth, noisy;
  for (int i = 0; i <= 1000; ++i) {
    const double x = 50.0 + 0.575 * i;
    smooth.push_back({x, 240.0 + 150.0 * std::sin(0.01 * i)});
    noisy.push_back({x, 240.0 + 20.0 * std::sin(0.03 * i) + noise(rng)});
  }
  for (const double tol : {0.01, 0.05, 0.5, 5.0}) {
    INFO("tolerance " << tol);
    for (const auto* points : {&smooth, &noisy}) {
      const std::vector<std::size_t> kept = simplified_indices(*points, tol);
      check_shape(*points, kept);
      CHECK(worst_dropped(*points, kept) <= tol);
    }
  }
  // The smooth curve needs few points at 0.05 px; the noise keeps more.
  CHECK(simplified_indices(smooth, 0.05).size() < 200);  // 155: a fifth of the points
  CHECK(simplified_indices(noisy, 0.05).size() > simplified_indices(smooth, 0.05).size());
}

TEST_CASE("simplified_indices: short, degenerate and non-finite polylines keep every point",
          "[scene][simplify]") {
  const auto all = [](std::size_t n) {
    std::vector<std::size_t> v(n);
    std::iota(v.begin(), v.end(), std::size_t{0});
    return v;
  };
  CHECK(simplified_indices({}, 0.05).empty());
  const std::vector<Vec2> two{{0, 0}, {1, 1}};
  CHECK(simplified_indices(two, 0.05) == all(2));
  const std::vector<Vec2> three{{0, 0}, {1, 0}, {2, 0}};
  CHECK(simplified_indices(three, 0.0) == all(3));
  CHECK(simplified_indices(three, 0.05) == std::vector<std::size_t>{0, 2});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec2> with_nan{{0, 0}, {1, 0}, {nan, 0}, {3, 0}, {4, 0}};
  CHECK(simplified_indices(with_nan, 0.05) == all(5));
  // A closed loop whose ends coincide: distances to the end point, the loop is kept.
  std::vector<Vec2> loop;
  for (int i = 0; i <= 64; ++i)
    loop.push_back({100 + 50 * std::cos(i * M_PI / 32), 100 + 50 * std::sin(i * M_PI / 32)});
  const auto kept = simplified_indices(loop, 0.05);
  check_shape(loop, kept);
  CHECK(kept.size() > 16);
  CHECK(worst_dropped(loop, kept) <= 0.05);
  // Repeated points collapse.
  const std::vector<Vec2> same(10, Vec2{3, 4});
  CHECK(simplified_indices(same, 0.05) == std::vector<std::size_t>{0, 9});
}
