// Counts heap allocations made by the calling thread, so tests can prove that a
// real-time step allocates nothing. Link teleop::test_alloc: it replaces the global
// operator new/delete (and malloc-family calls made through them).
#pragma once

#include <cstdint>

namespace teleop::testing {

// Allocations (operator new of any form) by this thread since program start.
[[nodiscard]] std::uint64_t thread_allocations() noexcept;

// Scope guard: allocations made by this thread while it lives.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(thread_allocations()) {}
  [[nodiscard]] std::uint64_t count() const noexcept { return thread_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace teleop::testing
