#include "exit_codes.hpp"

#include <filesystem>
#include <stdexcept>

#include "cli_values.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/output_folder.hpp"
#include "run_command.hpp"

namespace skelarm::cli {

const char* exit_code_help() {
  return "Exit codes: 0 success; 1 finished but failed (diverged, a threshold failed, an IK solve "
         "failed); 2 bad input or usage, or an output path refused (nothing written); 3 an "
         "output could not be written; 4 internal error (a bug, please report it); 130 / 143 "
         "stopped by SIGINT / SIGTERM (the unfinished output removed, earlier output kept).";
}

namespace {

ExitReport classify(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const Interrupted& e) {
    return {.code = 128 + e.signal(), .message = e.what()};
  } catch (const io::InputError& e) {
    return {.code = kExitBadInput, .message = e.what()};
  } catch (const io::OutputRefused& e) {
    return {.code = kExitBadInput, .message = std::string("--out ") + e.what()};
  } catch (const OutputError& e) {
    return {.code = kExitOutput, .message = e.what()};
  } catch (const std::filesystem::filesystem_error& e) {
    return {.code = kExitOutput, .message = e.what()};
  } catch (const UsageError& e) {
    return {.code = kExitBadInput, .message = e.what()};
  } catch (const std::invalid_argument& e) {
    return {.code = kExitBadInput, .message = e.what()};
  } catch (const std::exception& e) {
    return {.code = kExitInternal, .message = std::string("internal error: ") + e.what()};
  } catch (...) {
    return {.code = kExitInternal, .message = "internal error: an unknown exception"};
  }
}

}  // namespace

ExitReport exit_report(const std::exception_ptr& error) {
  // A signal often surfaces as another error first (ffmpeg stopped by the same Ctrl-C, a
  // cancelled write): the signal is what the user did, so it decides the code.
  if (const int sig = interrupt_signal()) {
    const Interrupted stop(sig);
    return {.code = 128 + sig, .message = stop.what()};
  }
  return classify(error);
}

}  // namespace skelarm::cli
