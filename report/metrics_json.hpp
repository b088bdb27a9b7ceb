#pragma once
/// @file metrics.json (schema_version 1): the metrics, the threshold outcomes and the verdict
/// as one JSON document whose key order is fixed. NaN and infinity are never written: such a
/// value is null and "unavailable" says why.

#include <nlohmann/json.hpp>
#include <vector>

#include "report/baseline.hpp"
#include "report/metrics.hpp"
#include "report/thresholds.hpp"

namespace skelarm::report {

/// metrics.json's schema_version.
inline constexpr int kMetricsSchemaVersion = 1;

/// The metrics.json document (dump it with .dump(2); doubles print shortest round-trip).
nlohmann::ordered_json to_json(const Metrics& m, const std::vector<ThresholdResult>& results);

/// The metrics.json document with a "baseline" block (after "thresholds") when `baseline` is
/// given; "passed" then also needs every baseline comparison to pass.
nlohmann::ordered_json to_json(const Metrics& m, const std::vector<ThresholdResult>& results,
                               const BaselineOutcome* baseline);

}  // namespace skelarm::report
