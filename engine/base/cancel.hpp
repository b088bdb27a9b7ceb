#pragma once
/// @file Stopping long engine loops from outside: a process-wide check that loops call between
/// units of work, so that a program can honour a signal in a stage that has no progress
/// callback of its own (the task → joint conversion of a long reference). The check throws to
/// stop the work; with none installed (the default), check_cancel() does nothing.

#include <atomic>

namespace skelarm {

/// A check that throws when the work is to stop (and returns otherwise).
using CancelCheck = void (*)();

namespace detail {
inline std::atomic<CancelCheck> g_cancel_check{nullptr};
}  // namespace detail

/// Installs `check` (null removes it). Thread-safe.
inline void set_cancel_check(CancelCheck check) {
  detail::g_cancel_check.store(check);
}

/// Calls the installed check, which may throw; loops call it every few hundred units of work.
inline void check_cancel() {
  if (const CancelCheck check = detail::g_cancel_check.load(std::memory_order_relaxed)) check();
}

}  // namespace skelarm
