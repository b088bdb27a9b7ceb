#pragma once
/// @file What the section readers of a scenario file share (internal to skelarm::io): the
/// enumeration keys, small located readers, hints for keys that belong elsewhere, and the key
/// lists of the settings variants' alternatives from which those hints are built.

#include <algorithm>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "engine/io/detail/table_reader.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/suggest.hpp"

namespace skelarm::io::detail {

using Rule = NumberRule;

constexpr std::string_view kPerJoint = "(one per joint)";

template <class Names>
inline std::string joined(const Names& names, bool quote_each) {
  std::string out;
  for (std::string_view n : names)
    out += (out.empty() ? "" : ", ") + (quote_each ? in_quotes(n) : std::string(n));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Enumerations: the engine parses the names; messages list them.

/// The names of enumeration E, in declaration order (to_string of 0, 1, … until it has none).
template <class E, class NameOf>
std::vector<std::string_view> enum_names(NameOf name_of) {
  std::vector<std::string_view> out;
  for (int i = 0; i < 64; ++i) {
    const std::string_view n = name_of(static_cast<E>(i));
    if (n == "?" || n == "unknown") break;
    out.push_back(n);
  }
  return out;
}

/// An enumeration key: its names (for messages) and the engine's parser.
template <class E>
struct EnumKey {
  std::vector<std::string_view> names;
  E (*parse)(std::string_view);

  std::string expected() const { return "one of " + joined(names, true); }

  /// The engine prefixes some messages with the key's own name ("schedule: …"); the location
  /// already names it.
  static std::string without_prefix(const std::string& message, const std::string& key_path) {
    const std::size_t dot = key_path.rfind('.');
    const std::string last = dot == std::string::npos ? key_path : key_path.substr(dot + 1);
    const std::string prefix = last + ": ";
    return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
  }

  E read(const ValueReader& v) const {
    if (v.kind() != ValueKind::string) v.fail_expected(expected());
    const std::string name = v.string();
    try {
      return parse(name);
    } catch (const std::invalid_argument& e) {
      v.fail(without_prefix(e.what(), v.key_path()));
    }
  }
  E required(TableReader& t, std::string_view key) const { return read(t.value(key, expected())); }
  E optional(TableReader& t, std::string_view key, E fallback) const {
    if (std::optional<ValueReader> v = t.optional_value(key)) return read(*v);
    return fallback;
  }
};

template <class E, class NameOf>
EnumKey<E> enum_key(NameOf name_of, E (*parse)(std::string_view)) {
  return EnumKey<E>{enum_names<E>(name_of), parse};
}

inline const EnumKey<TaskType>& task_types() {
  static const EnumKey<TaskType> k = enum_key<TaskType>(
      [](TaskType e) { return std::string_view(to_string(e)); }, &parse_task_type);
  return k;
}
inline const EnumKey<ControllerType>& controller_types() {
  static const EnumKey<ControllerType> k = enum_key<ControllerType>(
      [](ControllerType e) { return std::string_view(to_string(e)); }, &parse_controller_type);
  return k;
}
inline const EnumKey<Schedule>& schedules() {
  static const EnumKey<Schedule> k = enum_key<Schedule>(
      [](Schedule e) { return std::string_view(to_string(e)); }, &parse_schedule);
  return k;
}
inline const EnumKey<IkMethod>& ik_methods() {
  static const EnumKey<IkMethod> k = enum_key<IkMethod>(
      [](IkMethod e) { return std::string_view(to_string(e)); }, &parse_ik_method);
  return k;
}
inline const EnumKey<CurveType>& curve_types() {
  static const EnumKey<CurveType> k = enum_key<CurveType>(
      [](CurveType e) { return std::string_view(to_string(e)); }, &parse_curve_type);
  return k;
}
inline const EnumKey<Conversion>& conversions() {
  static const EnumKey<Conversion> k = enum_key<Conversion>(
      [](Conversion e) { return std::string_view(to_string(e)); }, &parse_conversion);
  return k;
}
inline const EnumKey<ReferenceInterpolation>& reference_interpolations() {
  static const EnumKey<ReferenceInterpolation> k = enum_key<ReferenceInterpolation>(
      [](ReferenceInterpolation e) { return std::string_view(to_string(e)); },
      &parse_reference_interpolation);
  return k;
}
inline const EnumKey<Interpolator>& interpolators() {
  static const EnumKey<Interpolator> k = enum_key<Interpolator>(
      [](Interpolator e) { return std::string_view(to_string(e)); }, &parse_interpolator);
  return k;
}

// ---------------------------------------------------------------------------------------------
// Small readers

/// A TOML integer satisfying `rule` that fits in an int.
inline int to_int(const ValueReader& v, const Rule& rule) {
  const std::int64_t x = v.integer(rule);
  if (x > INT_MAX || x < INT_MIN)
    v.fail("expected " + rule.describe(true) + " that fits in 32 bits, got " + v.describe());
  return static_cast<int>(x);
}

inline int int_or(TableReader& t, std::string_view key, int fallback, const Rule& rule) {
  if (std::optional<ValueReader> v = t.optional_value(key)) return to_int(*v, rule);
  return fallback;
}

/// A scalar or one value per joint, `fallback` when absent.
inline std::vector<double> gains_or(TableReader& t, std::string_view key,
                                    std::vector<double> fallback, std::size_t dof,
                                    const Rule& rule) {
  if (std::optional<ValueReader> v = t.optional_value(key))
    return v->scalar_or_numbers(dof, rule, kPerJoint);
  return fallback;
}

/// A key present here that belongs elsewhere, with the message that says where.
struct KeyHint {
  std::string_view key;
  std::string message;
};

/// finish(), but a leftover key with a hint fails with the hint's message.
inline void finish_with_hints(TableReader& t, const std::vector<KeyHint>& hints) {
  const std::vector<std::string> left = t.unconsumed_keys();
  if (!left.empty())
    for (const KeyHint& h : hints)
      if (h.key == left.front()) t.fail(h.key, h.message);
  t.finish();
}

inline std::string belongs_in(std::string_view section, std::string_view here) {
  return "this key belongs in [" + std::string(section) + "], not in [" + std::string(here) + "]";
}

// ---------------------------------------------------------------------------------------------
// Which keys each task / controller type reads: one list per alternative of the variants;
// the hints for a key of another type are built from these lists.

/// The keys of one variant alternative, besides `type` (and [task] duration, [controller]
/// model_error, which every type has).
template <class T>
struct FileKeys;

// The keys of each task type (besides type and duration).
template <>
struct FileKeys<ReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"target", "schedule"};
};
template <>
struct FileKeys<MultiTargetReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"targets", "active", "schedule"};
};
template <>
struct FileKeys<PeriodicCurveTask> {
  static constexpr std::string_view keys[] = {"curve", "center", "radius", "a",
                                              "b",     "phase",  "k",      "period"};
};
template <>
struct FileKeys<TrajectoryTrackingTaskSpec> {
  static constexpr std::string_view keys[] = {"file", "interpolator", "filter"};
};
template <>
struct FileKeys<JointTrajectoryTrackingTaskSpec> {
  static constexpr std::string_view keys[] = {"file", "interpolator", "filter"};
};
template <>
struct FileKeys<JointReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"q_target", "schedule"};
};

// The keys of each controller type (besides type and model_error).

template <>
struct FileKeys<ComputedTorqueSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<InverseDynamicsPdSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<JointPdSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<MpcSettings> {
  static constexpr std::string_view keys[] = {
      "horizon", "q_weight",     "dq_weight", "tau_weight",  "terminal_weight",
      "tau_max", "limit_weight", "max_iter",  "hard_limits", "endpoint_weight"};
};

template <>
struct FileKeys<VirtualSpringDamperSettings> {
  static constexpr std::string_view keys[] = {"k_task", "d_task", "c_joint"};
};
template <>
struct FileKeys<TimeVaryingStiffnessSettings> {
  static constexpr std::string_view keys[] = {"k0", "alpha", "zeta1", "c_joint"};
};
template <>
struct FileKeys<OnlineShapingSettings> {
  static constexpr std::string_view keys[] = {"k_task", "d_task", "c_joint", "r", "t1", "t2"};
};
template <>
struct FileKeys<PositionDependentShapingSettings> {
  static constexpr std::string_view keys[] = {"k_task", "d_task", "c_joint", "a", "t1", "t2"};
};
template <>
struct FileKeys<AdaptiveShapingSettings> {
  static constexpr std::string_view keys[] = {"k_task",  "d_task", "c_joint", "epsilon",
                                              "t_adapt", "t1",     "t2"};
};

/// The keys of a task-space task's conversion to joint space (TaskToJoints).
constexpr std::string_view kConversionKeys[] = {
    "conversion", "ik_method", "reference_dt", "reference_interpolation", "damping", "k_task"};

template <class T>
concept ConvertsToJoints = requires(T t) {
  t.to_joints;
};

/// Every key alternative T reads.
template <class T>
std::vector<std::string_view> keys_of() {
  std::vector<std::string_view> out(std::begin(FileKeys<T>::keys), std::end(FileKeys<T>::keys));
  if constexpr (ConvertsToJoints<T>)
    out.insert(out.end(), std::begin(kConversionKeys), std::end(kConversionKeys));
  return out;
}

/// keys_of each alternative of Variant, in order.
template <class Variant>
std::vector<std::vector<std::string_view>> keys_by_alternative() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<std::vector<std::string_view>>{
        keys_of<std::variant_alternative_t<I, Variant>>()...};
  }
  (std::make_index_sequence<std::variant_size_v<Variant>>{});
}

/// The default-constructed alternative number `index` of Variant.
template <class Variant>
Variant default_alternative(std::size_t index) {
  return [index]<std::size_t... I>(std::index_sequence<I...>) {
    Variant v;
    ((I == index ? (void)v.template emplace<I>() : void()), ...);
    return v;
  }
  (std::make_index_sequence<std::variant_size_v<Variant>>{});
}

inline bool contains(const std::vector<std::string_view>& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

/// For each key that another alternative of Variant reads and `chosen` does not: "not used
/// by <what> "<chosen>" (it is a key of: <the types that read it>)".
template <class Variant, class Enum>
std::vector<KeyHint> other_type_hints(Enum chosen, std::string_view what) {
  const std::vector<std::vector<std::string_view>> keys = keys_by_alternative<Variant>();
  const std::vector<std::string_view>& own = keys[static_cast<std::size_t>(chosen)];
  const std::string here = "not used by " + std::string(what) + " " + in_quotes(to_string(chosen)) +
                           " (it is a key of: ";
  std::vector<KeyHint> hints;
  std::vector<std::string_view> done;
  for (const std::vector<std::string_view>& type_keys : keys)
    for (std::string_view key : type_keys) {
      if (contains(own, key) || contains(done, key)) continue;
      done.push_back(key);
      std::vector<std::string_view> names;
      for (std::size_t i = 0; i < keys.size(); ++i)
        if (contains(keys[i], key)) names.push_back(to_string(static_cast<Enum>(i)));
      hints.push_back({key, here + joined(names, false) + ")"});
    }
  return hints;
}

/// [task] of a scenario file (or of a [task] override). When `base_dir` is set, task.file must
/// name an existing file there.
TaskSpec read_task(TableReader& t, const SkeletonSpec& skeleton,
                   const std::filesystem::path& base_dir);

/// [controller] of a scenario file (or of a [controller] override); n is the joint count. An
/// endpoint controller with a task without a target is an error at controller.type.
ControllerSpec read_controller(TableReader& t, std::size_t n, TaskType task);

/// `file` relative to `base_dir` unless absolute.
std::filesystem::path resolve_file(const std::filesystem::path& base_dir, const std::string& file);

}  // namespace skelarm::io::detail
