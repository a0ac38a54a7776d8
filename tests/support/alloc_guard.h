#pragma once
/// @file alloc_guard.h
/// Counts heap allocations made by the current thread while a guard is alive, to prove a
/// per-tick path allocation-free. Counts every global operator new and every malloc, calloc,
/// realloc, aligned_alloc and posix_memalign called from code linked into the test (the test
/// executables link with -Wl,--wrap for those), and switches Eigen's own check on
/// (EIGEN_RUNTIME_NO_MALLOC) for the guard's lifetime.

#include <cstddef>

namespace teleloco::test {

class AllocationGuard {
 public:
  AllocationGuard();
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  /// Allocations counted since this guard was created.
  std::size_t count() const;

 private:
  std::size_t start_;
  bool was_armed_;
};

}  // namespace teleloco::test
