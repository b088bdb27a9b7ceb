#pragma once
/// @file SHA-256 digests (FIPS 180-4), for the scenario hash of metrics.json.

#include <string>
#include <string_view>

namespace skelarm::report {

/// Lower-case hex SHA-256 of `data` (64 characters).
std::string sha256_hex(std::string_view data);

}  // namespace skelarm::report
