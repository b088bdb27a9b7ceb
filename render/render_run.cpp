#include "render/render_run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "render/scene/frame_sequence.hpp"
#include "render/scene/path_plot.hpp"
#include "render/scene/plot.hpp"
#include "render/scene/run_plots.hpp"
#include "render/scene/svg.hpp"
#include "render/text.hpp"

extern char** environ;

namespace skelarm::render {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Whether `program` is an executable file in one of the PATH folders.
bool on_path(std::string_view program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string_view rest(path);
  while (true) {
    const std::size_t colon = rest.find(':');
    const std::string_view dir = rest.substr(0, colon);
    // an empty PATH entry means the current folder
    const std::string file = (dir.empty() ? fs::path(".") : fs::path(dir)) / program;
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(file.c_str(), X_OK) == 0)
      return true;
    if (colon == std::string_view::npos) return false;
    rest.remove_prefix(colon + 1);
  }
}

std::string format_fps(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", fps);
  return buf;
}

// ffmpeg encoding raw RGB frames from a pipe into an H.264 file. SIGPIPE is blocked on this
// thread while the pipe is open, so an ffmpeg that exits early makes write() fail with EPIPE
// (reported with ffmpeg's exit status) instead of killing the program.
// ".NAME.tmp-PID.EXT" beside `file`.
fs::path hidden_temporary(const fs::path& file) {
  std::string name(1, '.');
  name += file.stem().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += file.extension().string();
  return file.parent_path() / name;
}

// ffmpeg's output options for `format` (the container named explicitly: the temporary file's
// extension alone would make ffmpeg write a .png as a still image). `odd_size`: the frame has an
// odd width or height, which yuv420p cannot hold, so it is padded by a pixel.
std::vector<std::string> encoder_args(VideoFormat format, bool odd_size) {
  std::vector<std::string> args;
  const bool yuv = format == VideoFormat::mp4 || format == VideoFormat::webm;
  if (yuv && odd_size) args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
  switch (format) {
    case VideoFormat::mp4:  // the index (moov) first, so a browser plays it while loading
      args.insert(args.end(), {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                               "-f", "mp4"});
      break;
    case VideoFormat::webm:  // VP9 at constant quality, the encoder's fastest setting
      args.insert(args.end(), {"-c:v", "libvpx-vp9", "-pix_fmt", "yuv420p", "-b:v", "0", "-crf",
                               "34", "-deadline", "realtime", "-cpu-used", "8", "-f", "webm"});
      break;
    case VideoFormat::gif:  // one palette for the whole clip, computed from its own frames
      args.insert(args.end(), {"-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse", "-loop", "0",
                               "-f", "gif"});
      break;
    case VideoFormat::apng:
      args.insert(args.end(), {"-c:v", "apng", "-plays", "0", "-f", "apng"});
      break;
  }
  return args;
}

class VideoPipe {
 public:
  // ffmpeg writes a hidden temporary file beside FILE (same extension, so the container is
  // the same) that finish() renames into place: a failed render leaves no half video.
  VideoPipe(const fs::path& file, int width, int height, double fps)
      : file_(file), tmp_(hidden_temporary(file)) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw std::runtime_error("cannot create a pipe to ffmpeg: " +
                               std::string(std::strerror(errno)));
    sigset_t pipe_set;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old_mask_);

    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    std::vector<std::string> args{"ffmpeg",   "-y",   "-loglevel", "error", "-f", "rawvideo",
                                  "-pix_fmt", "rgba", "-s",        size,    "-r", format_fps(fps),
                                  "-i",       "-"};
    const std::vector<std::string> encoder =
        encoder_args(*video_format_of(file), width % 2 != 0 || height % 2 != 0);
    args.insert(args.end(), encoder.begin(), encoder.end());
    args.push_back(tmp_.string());
    std::vector<char*> argv;
    for (std::string& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    const int rc = ::posix_spawnp(&pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      restore_signals();
      throw std::runtime_error("cannot start ffmpeg for " + file.string() + ": " +
                               std::strerror(rc));
    }
    fd_ = fds[1];
  }
  VideoPipe(const VideoPipe&) = delete;
  VideoPipe& operator=(const VideoPipe&) = delete;
  ~VideoPipe() {
    if (fd_ >= 0) {  // abandoned (an error or a signal): stop ffmpeg instead of letting it encode
      ::kill(pid_, SIGKILL);
      ::close(fd_);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      restore_signals();
    }
    std::error_code ec;
    if (!done_) fs::remove(tmp_, ec);
  }

  void write(const Image& image) {
    if (image.channels != 4)
      throw std::logic_error("VideoPipe: frames come from the canvas, RGBA; got " +
                             std::to_string(image.channels) + " channels");
    const std::uint8_t* p = image.pixels.data();
    std::size_t left = image.pixels.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int err = errno;
        finish();  // reports ffmpeg's exit status when it failed
        throw std::runtime_error("cannot send frames to ffmpeg for " + file_.string() + ": " +
                                 std::strerror(err));
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }

  // Close the pipe, wait for ffmpeg and check how it ended.
  void finish() {
    if (fd_ < 0) return;
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    restore_signals();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      std::error_code ec;
      fs::rename(tmp_, file_, ec);
      if (ec)
        throw std::runtime_error("cannot move the video into place as " + file_.string() + ": " +
                                 ec.message());
      done_ = true;
      return;
    }
    const std::string how =
        WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                          : "signal " + std::to_string(WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    throw std::runtime_error("ffmpeg failed to write " + file_.string() + " (" + how + ")");
  }

 private:
  void restore_signals() {
    // Drop a SIGPIPE raised by a write to the closed pipe before unblocking it.
    sigset_t pipe_set;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    const timespec zero{0, 0};
    while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
    }
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  }

  fs::path file_, tmp_;
  bool done_{false};
  pid_t pid_{-1};
  int fd_{-1};
  sigset_t old_mask_{};
};

// `text` written to `file` through a temporary file beside it, renamed into place, so a reader
// never sees half a file.
void write_svg_file(const std::string& text, const fs::path& file) {
  fs::path tmp = file;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  const bool ok = f != nullptr && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = f != nullptr && std::fclose(f) == 0;
  std::error_code ec;
  if (ok && closed) fs::rename(tmp, file, ec);
  if (!ok || !closed || ec) {
    const std::string why = ec ? ec.message() : std::string(std::strerror(errno));
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + file.string() + ": " + why);
  }
}

std::string frame_name(std::size_t j, int digits) {
  char buf[64];
  // digits ≤ 20, the most a size_t needs
  std::snprintf(buf, sizeof buf, "frames/frame_%0*zu.png", std::min(digits, 20), j);
  return buf;
}

// Files of an earlier rendering into the same folder that this one does not overwrite
// (a longer animation's extra frames, a plot this log has no data for) would be mistaken for
// this run's output.
void remove_stale(const fs::path& out, bool frames, const std::vector<RunPlot>& plots) {
  std::error_code ec;
  if (frames && fs::is_directory(out / "frames", ec))
    for (const fs::directory_entry& e : fs::directory_iterator(out / "frames")) {
      const std::string name = e.path().filename().string();
      if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".png") fs::remove(e.path());
    }
  for (const fs::path& f : run_plot_files()) {
    bool written = false;
    for (const RunPlot& p : plots)
      written = written || p.file == f;
    if (written) continue;
    fs::remove(out / f, ec);
    fs::remove(out / fs::path(f).replace_extension(".svg"), ec);
  }
}

// The checks that need no file and no GL context: a bad request fails before anything is
// drawn or written.
void check_request(const RenderInput& input, const RenderOptions& options) {
  if (input.log == nullptr) throw std::invalid_argument("render input has no log");
  if (options.width <= 0 || options.height <= 0)
    throw std::invalid_argument("image size must be positive, got " +
                                std::to_string(options.width) + "x" +
                                std::to_string(options.height));
  if (options.video && !video_format_of(*options.video))
    throw std::invalid_argument(options.video->string() + ": " + kVideoFormatsText);
  // The video lands by a rename: it may replace a regular file, never a link, FIFO or device.
  struct stat st {};
  if (options.video && ::lstat(options.video->c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw std::runtime_error(
        options.video->string() +
        ": is not a regular file (a symbolic link, FIFO, device or folder): the video is written "
        "only to a new path or over a regular file");
  if (options.video && !on_path("ffmpeg"))
    throw std::runtime_error(
        "--video needs the ffmpeg program (Debian package ffmpeg), which is not installed");
}

// Frame rate of the video: the log's own rate when every log frame is shown, else the
// requested one.
double video_fps(const std::vector<double>& times, const std::vector<double>& log_time,
                 double fps) {
  const std::size_t total = times.size();
  const bool all = total == log_time.size() && total > 1 && times == log_time;
  return all ? (total - 1) / (log_time.back() - log_time.front()) : fps;
}

// Digits of the frame number in file names: 5, more when there are 100000 frames or more.
int frame_digits(std::size_t total) {
  int digits = 5;
  for (std::size_t k = 100000; k < total; k *= 10)
    ++digits;
  return digits;
}

// A figure of the run (path.png or a plot) ready to draw: its scene and that scene as SVG.
struct Figure {
  fs::path png;     // relative to the output folder
  Scene scene;      // built once, for the PNG and the SVG
  std::string svg;  // scene_svg(scene)
};

// Every figure of the run with the time spent building scenes and SVG text.
struct Figures {
  std::vector<Figure> list;
  double scene_seconds{0.0};
  double svg_seconds{0.0};
};

// The figures' scenes and SVG text, measured with a font of their own (the canvas's font file,
// so the same measurements and scenes): this runs on its own thread while the GL context is
// created and the frames are drawn, since only drawing the PNGs needs the canvas.
Figures build_figures(const PlotSpec& path_spec, const std::vector<RunPlot>& plots) {
  const Font font;
  Figures out;
  out.list.reserve(plots.size() + 1);
  const auto add = [&](const PlotSpec& spec, const fs::path& png) {
    const auto t0 = Clock::now();
    Scene scene = plot_scene(spec, font);
    const auto t1 = Clock::now();
    std::string svg = scene_svg(scene, scene.width, scene.height);
    out.scene_seconds += seconds(t0, t1);
    out.svg_seconds += seconds(t1, Clock::now());
    out.list.push_back({.png = png, .scene = std::move(scene), .svg = std::move(svg)});
  };
  add(path_spec, "path.png");
  for (const RunPlot& p : plots)
    add(p.spec, p.file);
  return out;
}

// One rendering in progress: the canvas, the PNG writer and the time spent per stage.
class RunRenderer {
 public:
  RunRenderer(const RenderOptions& options, const fs::path& out, RenderResult& result)
      : options_(options),
        out_(out),
        result_(result),
        canvas_(options.backend, options.width, options.height),
        pool_(options.threads, options.png) {
    result_.renderer = canvas_.renderer();
  }

  const TextMetrics& metrics() const { return canvas_.text_metrics(); }

  // Build a scene with `build` (timed as scene time) and draw it into the image.
  template <class Build>
  void draw(Build build) {
    const auto t0 = Clock::now();
    build(scene_);
    scene_seconds_ += seconds(t0, Clock::now());
    canvas_.draw(scene_, image_);
  }

  // The animation: frames/ files and/or the video, with progress calls.
  void frames(const RenderInput& input) {
    const auto t0 = Clock::now();
    const double scene_before = scene_seconds_;
    frames_loop(input);
    // No wait for the encoders: their bounded queue keeps the loop at their pace, and the
    // figures' drawing overlaps the last frames' encoding.
    result_.frame_split = {.frames = result_.frames,
                           .scene = scene_seconds_ - scene_before,
                           .canvas = canvas_.timings(),
                           .encode = pool_.encode_seconds(),
                           .encoded = pool_.files_written(),
                           .wall = seconds(t0, Clock::now()),
                           .encoder_threads = pool_.threads()};
  }

  void frames_loop(const RenderInput& input) {
    const auto t0 = Clock::now();
    FrameSequence frames(input, options_, metrics());
    scene_seconds_ += seconds(t0, Clock::now());
    const std::vector<double>& times = frames.times();
    const std::size_t total = times.size();
    const int digits = frame_digits(total);
    std::optional<VideoPipe> video;
    if (options_.video)
      video.emplace(*options_.video, options_.width, options_.height,
                    video_fps(times, input.log->time(), options_.fps));
    for (std::size_t j = 0; j < total; ++j) {
      draw([&](Scene& scene) { frames.build(j, scene); });
      if (video) video->write(image_);
      if (options_.frames) submit(frame_name(j, digits));
      if (options_.progress) options_.progress(static_cast<long>(j + 1), static_cast<long>(total));
    }
    result_.frames = static_cast<long>(total);
    if (video) {
      video->finish();
      result_.files.push_back(options_.video->lexically_proximate(out_));
    }
  }

  // A figure built on the figure thread: its PNG drawn from the same scene, its SVG written
  // beside it (and kept for the report).
  void figure(Figure& f) {
    canvas_.draw(f.scene, image_);
    submit(f.png);
    const auto t0 = Clock::now();
    const fs::path svg = fs::path(f.png).replace_extension(".svg");
    write_svg_file(f.svg, out_ / svg);
    result_.files.push_back(svg);
    result_.svg_seconds += seconds(t0, Clock::now());
    result_.svgs.push_back({.file = svg, .markup = std::move(f.svg)});
  }

  // Wait for every file and fill in the timings.
  void finish(double scene_seconds_before) {
    pool_.wait();
    result_.scene_seconds = scene_seconds_before + scene_seconds_;
    result_.canvas = canvas_.timings();
    result_.encode_seconds = pool_.encode_seconds();
  }

 private:
  void submit(const fs::path& rel) {
    result_.files.push_back(rel);
    pool_.submit(std::move(image_), out_ / rel);
    image_ = pool_.spare_image();  // a written frame's buffer: no fresh zero-filled one per frame
  }

  const RenderOptions& options_;
  const fs::path& out_;
  RenderResult& result_;
  Canvas canvas_;
  PngWriterPool pool_;
  Scene scene_;
  Image image_;
  double scene_seconds_{0.0};
};

}  // namespace

std::optional<VideoFormat> video_format_of(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".mp4") return VideoFormat::mp4;
  if (ext == ".webm") return VideoFormat::webm;
  if (ext == ".gif") return VideoFormat::gif;
  if (ext == ".png" || ext == ".apng") return VideoFormat::apng;
  return std::nullopt;
}

std::string frame_split_text(const RenderResult::FrameSplit& f) {
  if (f.frames <= 0 || f.canvas.images <= 0) return {};
  const int threads = std::max(1, f.encoder_threads);
  auto ms = [&](double s) { return 1000.0 * s / static_cast<double>(f.frames); };
  const double scene = ms(f.scene), draw = ms(f.canvas.draw);
  const double readback = ms(f.canvas.readback);
  const double encode = f.encoded > 0 ? 1000.0 * f.encode / static_cast<double>(f.encoded) : 0.0;
  // The GL thread builds, draws and reads back one frame after the other; the encoders work
  // beside it, `threads` frames at a time.
  const double gl_stage = scene + draw + readback, encode_stage = encode / threads;
  const double limit = 1000.0 / std::max(gl_stage, encode_stage);
  const double rate = f.wall > 0.0 ? static_cast<double>(f.frames) / f.wall : 0.0;
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "%ld frames, per frame: scene %.3f ms, draw %.3f ms, read-back %.3f ms, PNG encode "
      "%.3f ms on %d thread%s (%.3f ms per frame); limit %.0f frames/s (the slowest "
      "stage at full overlap: %s); reached %.0f frames/s = %.0f %% of it",
      f.frames, scene, draw, readback, encode, threads, threads == 1 ? "" : "s", encode_stage,
      limit, gl_stage >= encode_stage ? "scene + draw + read-back on the GL thread" : "PNG encode",
      rate, 100.0 * rate / limit);
  return buf;
}

void limit_gl_threads(int threads) {
  if (std::getenv("LP_NUM_THREADS") != nullptr) return;
  ::setenv("LP_NUM_THREADS", std::to_string(std::max(0, threads)).c_str(), 1);
}

RenderResult render_run(const RenderInput& input, const RenderOptions& options,
                        const fs::path& out) {
  const auto wall_start = Clock::now();
  check_request(input, options);
  // Scenes that only need the log are checked before any file is touched.
  const auto t0 = Clock::now();
  const std::vector<RunPlot> plots = run_plots(input, options.width, options.height);
  const PlotSpec path_spec = path_plot_spec(input, options);
  const double spec_seconds = seconds(t0, Clock::now());

  // The figures need no GL: built beside the context creation and the frames. The future
  // joins the thread on every way out, before the scenes it reads go away.
  std::future<Figures> figures =
      std::async(std::launch::async, build_figures, std::cref(path_spec), std::cref(plots));
  RenderResult result;
  RunRenderer renderer(options, out, result);
  if (!plots.empty()) fs::create_directories(out / "plots");  // a bare recording may have none
  if (options.frames) fs::create_directories(out / "frames");
  remove_stale(out, options.frames, plots);
  if (options.frames || options.video) renderer.frames(input);
  Figures built = figures.get();
  for (Figure& f : built.list)
    renderer.figure(f);
  result.svg_seconds += built.svg_seconds;
  renderer.finish(spec_seconds + built.scene_seconds);
  result.wall_seconds = seconds(wall_start, Clock::now());
  return result;
}

}  // namespace skelarm::render
