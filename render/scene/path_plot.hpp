#pragma once
/// @file path.png of a run as a plot spec. Plain data out, no GL.

#include <optional>

#include "render/scene/plot.hpp"
#include "render/scene/render_input.hpp"

namespace skelarm::render {

/// path.png: endpoint path against the reference (equal aspect, metres), start and target
/// markers with tolerance rings, `options.ghosts` ghosted poses evenly spaced in time, legend
/// and title "scenario — controller". The axes zoom to the motion: the box of start, targets
/// (with their tolerance), reference and path plus a margin of 10 % of its larger side (at
/// least 1 cm); the ghosts (and the base, their first joint) are clipped to it, not widening it.
PlotSpec path_plot_spec(const RenderInput& input, const SceneOptions& options);

/// plots/path_error.png, only when the largest distance between path and reference (same
/// sample) is above zero and below one pixel of path.png's zoom: the reference and the path
/// with its deviation magnified ×N about the reference, N = 10^k chosen so the largest
/// deviation spans about 50 px; N in the title. nullopt otherwise or without a reference.
std::optional<PlotSpec> path_error_spec(const RenderInput& input, const SceneOptions& options);

}  // namespace skelarm::render
