#pragma once
/// @file A StateLog's numbers as CSV or JSON, for people who want them elsewhere.

#include <iosfwd>

#include "engine/sim/state_log.hpp"

namespace skelarm::io {

/// CSV: a header row `time,q.j1,q.j2,…` (a scalar channel is one column named after it; a
/// channel without column names numbers them 1..k), then one row per frame. Doubles are
/// printed so that they read back exactly; non-finite values as nan / inf / -inf. Text cells
/// (column names) that would start a spreadsheet formula (= + - @ tab CR) are prefixed with '
/// and quoted (OWASP CSV injection); number cells are written as numbers, -0.5 included.
void export_csv(const StateLog& log, std::ostream& out);

/// JSON: {"schema_version": 1, "producer", "created_at", "frames", "time": [...],
/// "channels": {name: {"unit", "label", "columns", "data": [[...], ...] or [...]}}}.
/// Non-finite values are written as null (JSON has no NaN) and listed in "non_finite".
void export_json(const StateLog& log, std::ostream& out);

}  // namespace skelarm::io
