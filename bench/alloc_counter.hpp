#pragma once
/// \file alloc_counter.hpp
/// Heap-allocation counters of the benchmark binary, which show zero allocations per
/// evaluation. alloc_counter.cpp replaces
/// the global operator new (every form) and, on glibc, malloc/calloc/realloc/memalign/
/// posix_memalign/aligned_alloc/valloc/pvalloc, forwarding to glibc. Both are needed: C++
/// containers go through operator new, but Eigen's aligned_malloc (dynamic-size temporaries) and
/// MuJoCo call malloc directly, so an operator-new counter alone would miss them.
/// Read the counters before and after a region; the difference is what the region allocated.
namespace rnsim::bench {

struct AllocCount {
  unsigned long operator_new = 0;  ///< calls of any global operator new / new[]
  unsigned long malloc = 0;        ///< calls of the malloc family (0 if not counted)
};

/// Counts since the program started.
AllocCount allocCount();

/// True when the malloc family is counted (glibc).
bool countsMalloc();

}  // namespace rnsim::bench
