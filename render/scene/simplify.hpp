#pragma once
/// @file Polyline simplification (Douglas–Peucker): which points of a polyline can go while
/// the line stays within a given distance of every one of them.

#include <cstddef>
#include <span>
#include <vector>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Indices of the points of `points` to keep, ascending: the first and the last always, and
/// between them (Douglas–Peucker, without recursion) the fewest the method finds such that
/// every dropped point lies within `tolerance` of the segment between the kept points around
/// it. Fewer than 3 points, a tolerance ≤ 0 or a non-finite point keep every point. O(n log n) for
/// smooth data, O(n²) at worst.
std::vector<std::size_t> simplified_indices(std::span<const Vec2> points, double tolerance);

}  // namespace skelarm::render
