#!/usr/bin/env bash
# A longer run of the input fuzzer (tests/fuzz/fuzz_inputs.cpp; ctest runs 60 s of it as
# fuzz_inputs_60s): mutants of every URDF under models/ and tests/models/ and every YAML file under
# models/examples/, through the CLI's calls. Usage: scripts/fuzz.sh [SECONDS] [SEED]
# (default 600 s, a seed from the clock; the seed is printed: the same seed and count repeat the
# same mutants). RNSIM_FUZZ_BUILD=build-asan fuzzes the sanitizer build (scripts/test-sanitize.sh).
# Findings: BUILD/fuzz-findings/finding-SEED-N-KIND-FILE; exit 1 when there are any.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
seed=${2:-$(date +%s)}
build="$here/${RNSIM_FUZZ_BUILD:-build-fuzz}"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DRNSIM_BUILD_BENCH=OFF
fi
cmake --build "$build" --target rnsim_fuzz_inputs -j "$(nproc 2>/dev/null || echo 2)"
echo "fuzz: $seconds s, --seed $seed, findings in $build/fuzz-findings"
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
exec "$build/tests/rnsim_fuzz_inputs" --root "$here" --seconds "$seconds" --seed "$seed" \
  --findings "$build/fuzz-findings"
