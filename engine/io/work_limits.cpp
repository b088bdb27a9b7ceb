#include "engine/io/work_limits.hpp"

#include <cmath>
#include <cstdio>

#include "engine/base/text.hpp"

namespace skelarm::io {

namespace {

WorkLimits& current_limits() {
  static WorkLimits limits;
  return limits;
}

}  // namespace

const WorkLimits& work_limits() {
  return current_limits();
}

void set_work_limits(const WorkLimits& limits) {
  current_limits() = limits;
}

double planned_steps(double duration, double dt) {
  return std::round(duration / dt);  // as the simulation counts them
}

double planned_log_bytes(double steps, std::size_t joints) {
  return (steps + 1.0) * 8.0 * (1.0 + 4.0 * static_cast<double>(joints));
}

double planned_frames(double duration, double dt, double fps) {
  if (fps * dt >= 1.0 - 1e-9) return planned_steps(duration, dt) + 1.0;  // every logged step
  return std::floor(duration * fps + 1e-9) + 1.0;
}

std::optional<std::string> log_frames_problem(double planned, double fps) {
  const WorkLimits& limits = work_limits();
  if (!limits.frames || planned <= limits.max_frames) return std::nullopt;
  return "the animation of the log would have " + count_text(planned) + " frames at " +
         format_number(fps) + " fps, more than the limit of " + count_text(limits.max_frames) +
         "; lower --fps or pass --no-frames" + raise_hint("--max-frames");
}

std::string count_text(double count) {
  if (std::isfinite(count) && std::fabs(count) < 1e15 && count == std::floor(count))
    return std::to_string(static_cast<long long>(count));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", count);
  return buf;
}

std::string raise_hint(const std::string& flag) {
  return "; raise the limit with " + flag + " N";
}

}  // namespace skelarm::io
