#pragma once
/// \file alloc_counter.hpp
/// Heap-allocation counters: the one counter behind every "allocates nothing" claim of the tests
/// and benchmarks (dynamics_test, integrators_test, h5_test, bench_coupling, bench_planner).
/// alloc_counter.cpp replaces the global operator new (every form) and, on glibc,
/// malloc/calloc/realloc/memalign/posix_memalign/aligned_alloc/valloc/pvalloc, forwarding to
/// glibc. Both are needed: C++ containers go through operator new, but Eigen's aligned_malloc
/// (dynamic-size temporaries), SUNDIALS, HDF5 and MuJoCo call malloc directly, so an operator-new
/// counter alone would miss them. operator new allocates through the counted malloc, so `malloc`
/// counts every heap allocation of the process and `operator_new` the C++ share of them.
/// Link alloc_counter.cpp into the executable itself (no other replacement of these functions in
/// the same binary). Read the counters before and after a region (or use AllocScope); the
/// difference is what the region allocated. To see where counted allocations come from: gdb,
/// a breakpoint on malloc enabled inside the region, `bt` (bench/README.md, "Allocations, counted
/// with malloc"). The namespace is rnsim::bench for the benchmarks that used it first.
namespace rnsim::bench {

struct AllocCount {
  unsigned long operator_new = 0;  ///< calls of any global operator new / new[]
  unsigned long malloc = 0;        ///< calls of the malloc family (0 if not counted)
};

/// Counts since the program started.
AllocCount allocCount();

/// True when the malloc family is counted (glibc).
bool countsMalloc();

/// Counts from its construction on.
class AllocScope {
 public:
  AllocScope() : before_(allocCount()) {}
  /// Allocations since construction.
  AllocCount sinceStart() const {
    const AllocCount now = allocCount();
    return {now.operator_new - before_.operator_new, now.malloc - before_.malloc};
  }

 private:
  AllocCount before_;
};

}  // namespace rnsim::bench
