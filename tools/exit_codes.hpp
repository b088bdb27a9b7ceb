#pragma once
/// @file The exit codes of the skelarm command and the exception that leads to each.

#include <exception>
#include <string>

namespace skelarm::cli {

/// The exit codes, as `skelarm --help` and the README list them.
enum ExitCode : int {
  kExitOk = 0,         ///< success
  kExitFailed = 1,     ///< finished but failed: diverged, a threshold failed, an IK solve failed
  kExitBadInput = 2,   ///< bad input or usage, or an output path refused (nothing written)
  kExitOutput = 3,     ///< an output could not be written
  kExitInternal = 4,   ///< an internal error (a bug): please report it
  kExitSigint = 130,   ///< stopped by SIGINT (128 + 2)
  kExitSigterm = 143,  ///< stopped by SIGTERM (128 + 15)
};

/// The exit-code table printed at the end of `skelarm --help`.
const char* exit_code_help();

/// What an exception that ended a command (or one batch run) comes to.
struct ExitReport {
  int code{kExitInternal};  ///< one of ExitCode
  std::string message;      ///< one line without the "skelarm: " prefix
};

/// Classifies `error`: input and usage errors → 2, output errors → 3, Interrupted (or any error
/// after a SIGINT/SIGTERM arrived) → 128 + signal, any other exception → 4 "internal error: …".
ExitReport exit_report(const std::exception_ptr& error);

}  // namespace skelarm::cli
