#pragma once
/// @file The RunRecord: what a StateLog's [extra.run] table says about the run that wrote it
/// (spec/statelog-format.md), written and read in this one place.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "engine/io/scenario.hpp"
#include "engine/sim/meta.hpp"
#include "engine/sim/simulate.hpp"

namespace skelarm::io {

/// [extra.run]. Every field is optional: logs of the Python reference implementation carry
/// only duration, dt, grav_vec and enforce_limits, and a log without a status counts as a run
/// that completed.
struct RunRecord {
  std::optional<double> duration{};                ///< s, the simulated duration asked for
  std::optional<double> dt{};                      ///< s, the step
  std::optional<Eigen::Vector2d> gravity{};        ///< m/s², grav_vec = [gx, gy]
  std::optional<bool> enforce_limits{};            ///< hard joint stops were on
  std::optional<RunStatus> status{};               ///< "ok" or "diverged"
  std::optional<double> diverged_at{};             ///< s, when the run diverged
  std::optional<std::string> reason{};             ///< why the run diverged
  std::optional<std::int64_t> limit_contacts{};    ///< entries of a joint into a hard stop
  std::optional<std::int64_t> ik_not_converged{};  ///< IK samples of the reference not converged
  std::optional<double> ik_max_residual{};         ///< m, the largest IK residual

  /// The record says the run diverged.
  bool diverged() const { return status == RunStatus::diverged; }
  bool operator==(const RunRecord&) const = default;
};

/// The record of a run built by build_run and simulated into `run`.
RunRecord run_record(const BuiltRun& built, const ControlledRun& run);

/// The [extra.run] table of `r`: duration, dt, grav_vec, enforce_limits, status, diverged_at,
/// reason, limit_contacts, ik_not_converged, ik_max_residual in this order, each only when set.
MetaValue to_meta(const RunRecord& r);

/// The record in `extra` (a StateLog's [extra] table), or nullopt when it has no "run" entry.
/// Keys this program does not know are left alone (they stay in `extra`). Throws InputError
/// naming `source` and the key ("extra.run.grav_vec: expected 2 finite numbers, got …") when
/// a known key has the wrong type or value.
std::optional<RunRecord> read_run_record(const MetaValue& extra, const std::string& source = "");

}  // namespace skelarm::io
