#pragma once
/// @file Rendering one run: animation frames, path.png and plots/*.png from a StateLog plus
/// the plain facts of its scenario (no file formats, no scenario parsing here).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/canvas.hpp"
#include "render/png.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/render_input.hpp"

namespace skelarm::render {

/// How to render (the scenario's [render] table with command-line overrides applied): the
/// scene settings plus what only drawing and writing need.
struct RenderOptions : SceneOptions {
  bool frames{true};                    ///< write frames/frame_NNNNN.png
  Backend backend{Backend::automatic};  ///< off-screen GL implementation
  int threads{0};    ///< PNG encoder threads; 0 = all hardware threads (a batch sets its share)
  PngOptions png{};  ///< PNG encoder settings
  /// Also pipe the frames to ffmpeg into this file (absolute, or relative to the working folder);
  /// its extension picks the format (video_format_of). Works with `frames` false too.
  std::optional<std::filesystem::path> video;
  /// Called after each frame (frame index, total); may throw to abort.
  std::function<void(long, long)> progress;
};

/// A figure written as SVG, with its markup (so a report can inline it without reading it back).
struct SvgFigure {
  std::filesystem::path file;  ///< relative to the output folder, e.g. "plots/torque.svg"
  std::string markup;          ///< the file's contents
};

/// What was written and what it cost.
struct RenderResult {
  long frames{0};  ///< animation frames drawn (0 without frames and video)
  std::vector<std::filesystem::path> files;  ///< relative to the output folder, in write order
  std::string renderer;                      ///< Canvas::renderer()
  std::vector<SvgFigure> svgs;  ///< path.svg and plots/*.svg as written, in write order
  double scene_seconds{0.0};    ///< building scenes (CPU; the figures' on their own thread)
  CanvasTimings canvas;         ///< draw / read-back
  double encode_seconds{0.0};   ///< PNG encode + write (summed over threads)
  double svg_seconds{0.0};      ///< making and writing path.svg and plots/*.svg (CPU)
  double wall_seconds{0.0};     ///< the whole render_run call
  /// The animation's share alone: its frame loop, until its last frame is handed to the
  /// encoders (which finish the queue while the figures are drawn).
  struct FrameSplit {
    long frames{0};          ///< frames drawn
    double scene{0.0};       ///< building their scenes (s)
    CanvasTimings canvas;    ///< drawing and reading them back
    double encode{0.0};      ///< encoding and writing the PNGs done by then (CPU-s, all encoders)
    long encoded{0};         ///< PNGs written by then (encode / encoded = per frame)
    double wall{0.0};        ///< the loop's wall time (s)
    int encoder_threads{0};  ///< PNG encoder threads
  } frame_split;             ///< zero without frames
};

/// The per-frame split of the animation for --verbose: scene, draw, read-back and PNG encode in
/// ms per frame, the machine's limit (the slowest stage at full overlap: the GL thread's
/// scene + draw + read-back are one stage, the encoders share theirs) and the fraction of it
/// the frame loop reached. Empty without frames.
std::string frame_split_text(const RenderResult::FrameSplit& split);

/// The animation formats --video writes, by the file's extension.
enum class VideoFormat {
  mp4,   ///< .mp4: H.264 (yuv420p), fast-start (the moov index before the media data)
  webm,  ///< .webm: VP9 (yuv420p) at constant quality
  gif,   ///< .gif: one palette made from the clip (ffmpeg palettegen + paletteuse)
  apng,  ///< .png or .apng: animated PNG, looping
};

/// What --video accepts, for messages: "the video must end in .mp4, .webm, .gif or .png …".
inline constexpr const char* kVideoFormatsText =
    "the video must end in .mp4, .webm, .gif or .png (animated PNG; .apng too)";

/// The format of a video file by its extension (case-insensitive); nullopt when --video does
/// not write that kind of file.
std::optional<VideoFormat> video_format_of(const std::filesystem::path& file);

/// Make llvmpipe rasterise with `threads` threads of its own (0: on the drawing thread) in every
/// GL context created afterwards, by setting LP_NUM_THREADS, unless the environment sets it
/// already (the user's choice wins). Mesa reads it when the first canvas loads it, so call this
/// before the first canvas and before starting threads (it changes the environment).
void limit_gl_threads(int threads);

/// Render everything into `out` (frames/, path.png and path.svg, plots/*.png and *.svg: each
/// picture's scene is built once and written both ways; the figures' scenes and SVG text are
/// built on a thread of their own while the GL context is created and the frames drawn). Throws
/// std::invalid_argument before any work for a video of an unknown format, GlUnavailable when no GL
/// context can be created, std::runtime_error when a file cannot be written or ffmpeg fails, or
/// (before any work) when the video path holds something other than a regular file.
RenderResult render_run(const RenderInput& input, const RenderOptions& options,
                        const std::filesystem::path& out);

}  // namespace skelarm::render
