#pragma once
/// @file path.png of a run as a plot spec. Plain data out, no GL.

#include "render/scene/plot.hpp"
#include "render/scene/render_input.hpp"

namespace skelarm::render {

/// path.png: endpoint path against the reference (equal aspect, metres), start and target
/// markers with tolerance rings, `options.ghosts` ghosted poses evenly spaced in time, legend
/// and title "scenario — controller".
PlotSpec path_plot_spec(const RenderInput& input, const SceneOptions& options);

}  // namespace skelarm::render
