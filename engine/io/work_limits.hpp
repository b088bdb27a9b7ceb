#pragma once
/// @file Caps on the work a scenario may ask for (simulation steps, animation frames, ghosts,
/// frame size), far above any normal use, checked when the scenario is loaded so that a hostile
/// or careless file is refused before any work rather than running for hours or exhausting
/// memory. The caps belong to whoever runs skelarm, not to the file: a scenario cannot raise
/// them; the command line can (--max-steps, --max-log-gib, --max-frames, --max-ghosts).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace skelarm::io {

/// The largest width or height of a frame, pixels ([render].size and --size): a fixed cap.
inline constexpr int kMaxFrameSide = 8192;

/// Each cap is a count (a double, so that +inf means "no cap" and an absurd planned count such
/// as 1e300 compares without overflow).
/// The caps in force and what the command line changes about the animation.
struct WorkLimits {
  double max_steps{1e8};   ///< simulation steps, task.duration / simulator.dt
  double max_frames{1e5};  ///< animation frames planned from duration and fps
  int max_ghosts{1000};    ///< [render].ghosts
  /// Memory of a log, GiB: of the simulated one (see planned_log_bytes) and of the uncompressed
  /// members of one read (the zip-bomb cap of read_state_log; infinite = kMaxLogDataBytes).
  double max_log_gib{1.0};
  /// The --fps that replaces [render].fps in the frame count; nullopt: the scenario's.
  std::optional<double> fps_override{};
  /// False when no frames are drawn (--no-render, --no-frames): the frame cap does not apply.
  bool frames{true};
};

/// The limits the loader checks against (the defaults until set_work_limits).
const WorkLimits& work_limits();
/// Replaces the limits; call before loading (the CLI does it once, before any worker starts).
void set_work_limits(const WorkLimits& limits);

/// The number of steps a run of `duration` s at `dt` s takes (rounded up), as a double so that
/// an absurd ratio (1e300) stays representable.
double planned_steps(double duration, double dt);

/// A lower bound of the memory a run's log takes: per step its time and, per joint, q, dq,
/// the torque and the reference (8-byte numbers; the real log has more channels).
double planned_log_bytes(double steps, std::size_t joints);

/// The number of animation frames of a run of `duration` s logged every `dt` s and drawn at
/// `fps`: duration × fps + 1, or one per logged step when fps reaches the log's rate (as
/// render::frame_times plans them).
double planned_frames(double duration, double dt, double fps);

/// For `render LOG`: why drawing `planned` frames (render::planned_frame_count of the log's
/// times) at `fps` is refused under work_limits(), nullopt when it is not.
std::optional<std::string> log_frames_problem(double planned, double fps);

/// A count as messages print it: its digits up to 10^15 ("100000000"), else three significant
/// digits ("2e+300"), "inf" when unbounded.
std::string count_text(double count);

/// The message tail that names the flag raising a limit: "; raise the limit with --max-steps".
std::string raise_hint(const std::string& flag);

}  // namespace skelarm::io
