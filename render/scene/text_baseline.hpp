#pragma once
/// @file Where a Text's baseline lies relative to its anchor: one rule for the GL canvas and
/// the SVG writer, so both put a label at the same height.

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Offset (px) from a text's anchor to its baseline along the text's own "down" direction, for
/// a font with `ascent` and `descent` (both positive, px): top = ascent line at the anchor,
/// middle = halfway between the ascent and descent lines, bottom = descent line.
inline double baseline_offset(VAlign valign, double ascent, double descent) {
  switch (valign) {
    case VAlign::top:
      return ascent;
    case VAlign::middle:
      return 0.5 * (ascent - descent);
    case VAlign::baseline:
      return 0.0;
    case VAlign::bottom:
      return -descent;
  }
  return 0.0;
}

}  // namespace skelarm::render
