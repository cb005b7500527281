#!/usr/bin/env bash
# The shared-library build (-DBUILD_SHARED_LIBS=ON), checked once by hand rather than in CI (it
# compiles every library and the binary a second time; docs/install.md gives the measured time):
# configures BUILD_DIR without tests, benchmarks or MuJoCo, builds what is installed (the rnsim
# binary pulls in every library), then runs consumer_test.sh on it: install, move the prefix
# (the binary and the libraries find each other by RUNPATH $ORIGIN), build the consumer with
# find_package and pkg-config, and compare both plans with the installed binary's. Then lists
# how many dynamic symbols each installed library exports and how many of them are rnsim::detail.
# usage: [JOBS=N] tests/install/shared_check.sh BUILD_DIR   (e.g. build-shared; N build jobs, default 1)
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$1; jobs=${JOBS:-1}
mkdir -p "$build"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON \
      -DRNSIM_BUILD_TESTS=OFF -DRNSIM_BUILD_BENCH=OFF -DRNSIM_WITH_MUJOCO_ORACLE=OFF > "$build/configure.log"
cmake --build "$build" -j "$jobs" --target rnsim
"$src/tests/install/consumer_test.sh" "$build" "$src" "$build/consumer_test"
p=$build/consumer_test/moved
for lib in "$p"/lib/librnsim_*.so; do
  runpath=$(readelf -d "$lib" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
  all=$(nm -D --defined-only -C "$lib" | grep -c ' [TWVBDR] ' || true)
  detail=$(nm -D --defined-only -C "$lib" | grep ' [TWVBDR] ' | grep -c 'rnsim::detail::' || true)
  echo "$(basename "$lib"): RUNPATH '$runpath', $all exported symbols, $detail in rnsim::detail"
done
echo "bin/rnsim: RUNPATH '$(readelf -d "$p/bin/rnsim" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')'"
echo "shared_check: passed"
