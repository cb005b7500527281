#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer (RNSIM_SANITIZE,
# GCC's -fsanitize=address,undefined) in build-asan/: a memory error, a leak or undefined behaviour
# anywhere (libraries, tests, the rnsim binary the CLI tests run, the fuzz driver) fails the test
# that met it. Usage: scripts/test-sanitize.sh [extra cmake arguments]. docs/results.md, "Tests".
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/install-deps.sh"
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$here/build-asan" -DCMAKE_BUILD_TYPE=Release -DRNSIM_SANITIZE=ON -DRNSIM_BUILD_BENCH=OFF "$@"
cmake --build "$here/build-asan" -j "$jobs"
cd "$here/build-asan"
# undefined behaviour stops the program with its stack (the build also has -fno-sanitize-recover);
# ASan's leak check is on (LeakSanitizer, at exit of every test and of every rnsim the CLI tests run)
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# allocator_may_return_null: a request no allocator can meet returns NULL, as in the normal build,
# instead of aborting (Debian's HDF5 asks for petabytes when a damaged plan file's header says so,
# and then reports the failure: DamagedPlan.ByteDamagedCopiesNeverCrashOrHang)
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
# leaks inside Debian's HDF5 on damaged files are its own (tests/sanitize/lsan.supp says which)
export LSAN_OPTIONS=suppressions=$here/tests/sanitize/lsan.supp:print_suppressions=0
# Left out: the tests that count heap allocations (dynamics_test, integrators_test, h5_test,
# model_in_files_test: *AllocateNothing*, *AllocatesNothing*, *AllocatesOnlyIn*).
# tests/support/alloc_counter.cpp counts by replacing malloc and operator new, which ASan must own;
# in this build it replaces nothing and counts nothing. The normal suite (scripts/test.sh) runs them.
# Also left out: sweep_mpi. OpenMPI's plugins (unloaded before the leak check, so their frames
# read "<unknown module>" and cannot be suppressed by name) leave about 120 kB of strdup'ed
# strings at every rank's exit; the sweep code under mpirun is the same as under threads, which
# the other sweep tests check here.
ctest --output-on-failure -j "$jobs" -E 'AllocateNothing|AllocatesNothing|AllocatesOnlyIn|sweep_mpi'
