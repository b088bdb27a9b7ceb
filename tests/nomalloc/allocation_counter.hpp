#pragma once
/// @file What the no-allocation tests measure with: the counting allocator's totals (its malloc
/// family replacement lives in nomalloc_test.cpp), a counter over a scope, and a scope that also
/// lowers Eigen's malloc flag.

#include <Eigen/Core>

namespace skelarm::nomalloc {

/// True when the counting allocator replaces malloc (glibc, not under ASan).
bool counting_allocator_active();
/// Heap allocations since start-up.
long allocations_so_far();
/// Those of them made while Eigen's malloc flag forbade allocation.
long forbidden_so_far();

/// Counts the allocations made during its lifetime.
class AllocationCounter {
 public:
  AllocationCounter() : start_(allocations_so_far()), forbidden_start_(forbidden_so_far()) {}
  /// Allocations since construction.
  long allocations() const { return allocations_so_far() - start_; }
  /// Forbidden allocations since construction.
  long forbidden() const { return forbidden_so_far() - forbidden_start_; }

 private:
  long start_, forbidden_start_;
};

/// Forbids Eigen allocations (Eigen asserts in builds without NDEBUG) and counts all of them.
class NoMallocScope {
 public:
  NoMallocScope() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
  /// Allocations since construction.
  long allocations() const { return counter_.allocations(); }

 private:
  AllocationCounter counter_;
};

/// Keeps a result observable so the optimiser cannot drop the calls under test.
template <class T>
void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

}  // namespace skelarm::nomalloc
