#pragma once
/// @file The fixed colours of skelarm's pictures: Matplotlib's tab10 cycle for links and plot
/// series, and the neutral colours of axes, grids and reference paths.

#include <array>

#include "render/scene/scene.hpp"

namespace skelarm::render::palette {

/// Matplotlib's "tab10" qualitative cycle (tab:blue … tab:cyan), in its order.
inline constexpr std::array<Color, 10> tab10{{{31, 119, 180},
                                              {255, 127, 14},
                                              {44, 160, 44},
                                              {214, 39, 40},
                                              {148, 103, 189},
                                              {140, 86, 75},
                                              {227, 119, 194},
                                              {127, 127, 127},
                                              {188, 189, 34},
                                              {23, 190, 207}}};

/// Colour of link (or joint series) `i` (0-based), cycling through tab10.
inline constexpr Color cycle(int i) {
  return tab10[static_cast<std::size_t>((i % 10 + 10) % 10)];
}

inline constexpr Color axis{38, 38, 38};            ///< axes box, ticks, tick labels
inline constexpr Color grid{224, 224, 224};         ///< grid lines
inline constexpr Color legend_edge{204, 204, 204};  ///< legend frame
inline constexpr Color reference{128, 128, 128};    ///< task reference path (dashed)
inline constexpr Color path{0, 0, 0};               ///< endpoint path / trail
inline constexpr Color joint{51, 51, 51};           ///< joint disks
inline constexpr Color base{90, 90, 90};            ///< the fixed base
inline constexpr Color force{200, 0, 0};            ///< disturbance force arrow
inline constexpr Color start{44, 160, 44};          ///< start marker (tab:green)
inline constexpr Color caption_box{245, 245, 245};  ///< frame caption background
inline constexpr Color threshold{200, 0, 0};        ///< a CI bound and its crossing mark
inline constexpr Color disturbance{226, 222, 246};  ///< disturbance windows (shaded)
inline constexpr Color limit_band{236, 236, 236};   ///< the region beyond a joint limit
/// The moving spring equilibrium of an endpoint controller (tab:cyan, outlined in black).
inline constexpr Color equilibrium{23, 190, 207};

}  // namespace skelarm::render::palette
