#pragma once
/// @file A Scene as an SVG document: the vector twin of the GL canvas's PNG (same items, same
/// order, same pixel coordinates), with text kept as <text> so it stays sharp and searchable.

#include <string>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Ascent of DejaVu Sans (hhea ascender 1901 of 2048 units per em), the font the canvas draws
/// with: where an SVG text's baseline goes for VAlign::top and middle.
inline constexpr double kSvgFontAscentEm = 1901.0 / 2048.0;
/// Descent of DejaVu Sans (hhea descender −483 of 2048 units per em), for VAlign::bottom/middle.
inline constexpr double kSvgFontDescentEm = 483.0 / 2048.0;

/// How far (pixels of the scene) an SVG polyline may pass from a point of the scene's polyline
/// it leaves out. A 1001-sample series over 575 px has points 0.5 px apart, most of them on a
/// straight or gently curved stretch: at 0.05 px (a twentieth of a pixel, invisible below 20x
/// zoom) the default run's six figures shrink from 248 to 100 kB.
inline constexpr double kSvgSimplifyPx = 0.05;

/// `scene` as a standalone SVG 1.1 document (UTF-8, no XML declaration, so it can also be
/// inlined in HTML) shown at `width` × `height` CSS pixels; its viewBox is the scene's own
/// pixel grid (0 0 scene.width scene.height), so a different display size scales it. Every item
/// becomes one element in drawing order: a Polyline a <polyline> (<polygon> when closed, with
/// fill none; dashes as stroke-dasharray), a Disk a filled <circle>, a Ring a stroked <circle>,
/// an Arrow a <g> of shaft and filled head <polygon>, a Rect a <rect>, a Text a <text> in
/// DejaVu Sans at the same size, anchor, alignment and rotation. Coordinates are pixels with
/// two decimals (world items mapped through scene.view). A polyline keeps only the points it
/// needs to pass within kSvgSimplifyPx of every point of the scene's (simplified_indices).
std::string scene_svg(const Scene& scene, int width, int height);

}  // namespace skelarm::render
