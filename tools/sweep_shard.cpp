/// @file Resolving a sweep's shard (sweep_shard.hpp).

#include "sweep_shard.hpp"

#include <charconv>
#include <cstdlib>

#include "cli_values.hpp"

namespace skelarm::cli {

namespace {

/// A non-negative decimal integer (no sign, no spaces), or nullopt.
std::optional<std::size_t> parse_count(std::string_view text) {
  std::size_t v = 0;
  if (text.empty()) return std::nullopt;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size()) return std::nullopt;
  return v;
}

std::size_t required_count(const Environment& env, const std::string& name,
                           const std::string& why) {
  const std::optional<std::string> text = env(name);
  if (!text) throw UsageError(why + " needs " + name + " as well");
  const std::optional<std::size_t> v = parse_count(*text);
  if (!v) throw UsageError(name + ": expected a non-negative integer, got \"" + *text + "\"");
  return *v;
}

Shard checked(Shard s) {
  if (s.count == 0) throw UsageError(s.source + ": the shard count must be at least 1");
  if (s.index >= s.count)
    throw UsageError(s.source + ": shard " + std::to_string(s.index) + " of " +
                     std::to_string(s.count) + " does not exist (shards are 0 to " +
                     std::to_string(s.count - 1) + ")");
  return s;
}

Shard from_option(const std::string& text) {
  const std::size_t slash = text.find('/');
  const std::optional<std::size_t> i = slash == std::string::npos
                                           ? std::nullopt
                                           : parse_count(std::string_view(text).substr(0, slash));
  const std::optional<std::size_t> n = slash == std::string::npos
                                           ? std::nullopt
                                           : parse_count(std::string_view(text).substr(slash + 1));
  if (!i || !n) throw UsageError("--shard: expected I/N (e.g. 0/4), got \"" + text + "\"");
  return checked({.index = *i, .count = *n, .source = "--shard"});
}

/// Slurm numbers array tasks by their ID (--array=0-39:4 gives 0, 4, …, 36); the shard is the
/// task's position among them.
Shard from_slurm(const Environment& env, const std::string& id_text) {
  const std::string why = "SLURM_ARRAY_TASK_ID";
  const std::optional<std::size_t> id = parse_count(id_text);
  if (!id) throw UsageError(why + ": expected a non-negative integer, got \"" + id_text + "\"");
  const std::size_t count = required_count(env, "SLURM_ARRAY_TASK_COUNT", why);
  const std::size_t min = required_count(env, "SLURM_ARRAY_TASK_MIN", why);
  const std::size_t step =
      env("SLURM_ARRAY_TASK_STEP") ? required_count(env, "SLURM_ARRAY_TASK_STEP", why) : 1;
  if (step == 0 || *id < min || (*id - min) % step != 0)
    throw UsageError(why + " " + id_text + " is not in the array starting at " +
                     std::to_string(min) + " with step " + std::to_string(step));
  return checked({.index = (*id - min) / step, .count = count, .source = why});
}

}  // namespace

Shard resolve_shard(const std::optional<std::string>& shard_option,
                    const std::optional<std::size_t>& shards, const Environment& env) {
  if (shard_option) {
    if (shards) throw UsageError("--shards is for JOB_COMPLETION_INDEX; --shard I/N says both");
    return from_option(*shard_option);
  }
  if (const std::optional<std::string> id = env("SLURM_ARRAY_TASK_ID")) return from_slurm(env, *id);
  if (const std::optional<std::string> k = env("JOB_COMPLETION_INDEX")) {
    const std::optional<std::size_t> index = parse_count(*k);
    if (!index)
      throw UsageError("JOB_COMPLETION_INDEX: expected a non-negative integer, got \"" + *k + "\"");
    if (!shards)
      throw UsageError("JOB_COMPLETION_INDEX is set: give the job's completions as --shards N");
    return checked({.index = *index, .count = *shards, .source = "JOB_COMPLETION_INDEX"});
  }
  if (shards) throw UsageError("--shards N needs JOB_COMPLETION_INDEX (or use --shard I/N)");
  return {.index = 0, .count = 1, .source = "the whole sweep"};
}

Environment process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    if (const char* v = std::getenv(name.c_str())) return std::string(v);
    return std::nullopt;
  };
}

}  // namespace skelarm::cli
