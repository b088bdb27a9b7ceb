#pragma once
/// @file SHA-256 digests (OpenSSL's EVP API), for the scenario hash of metrics.json.

#include <string>
#include <string_view>

namespace skelarm::report {

/// Lower-case hex SHA-256 of `data` (64 characters). Throws std::runtime_error when OpenSSL
/// fails (it does not for in-memory input short of running out of memory).
std::string sha256_hex(std::string_view data);

}  // namespace skelarm::report
