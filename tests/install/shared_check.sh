#!/usr/bin/env bash
# The shared-library build (-DBUILD_SHARED_LIBS=ON), ctest's install_shared (tests/install/
# CMakeLists.txt; docs/install.md gives the measured time): configures BUILD_DIR without tests,
# benchmarks or MuJoCo, builds what is installed (the rnsim binary pulls in every library; the
# Python module when the configure found pybind11), then runs consumer_test.sh on it: install,
# move the prefix (binary, libraries and module find each other by RUNPATH $ORIGIN), build the
# consumer with find_package and pkg-config, compare both plans with the installed binary's, and
# `import rnsim` from the moved prefix. Then checks what the installed libraries export
# (cmake/rnsim_exports.map): only rnsim's own names, nothing of the SUNDIALS glue outside
# rnsim::detail, and that the module is linked to the shared libraries, not a static copy.
# usage: [JOBS=N] tests/install/shared_check.sh BUILD_DIR [CXX]   (N build jobs, default 1)
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$1; jobs=${JOBS:-1}; cxx=${2:-c++}
fail() { echo "shared_check: $*" >&2; exit 1; }
mkdir -p "$build"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DCMAKE_CXX_COMPILER="$cxx" \
      -DRNSIM_BUILD_TESTS=OFF -DRNSIM_BUILD_BENCH=OFF -DRNSIM_WITH_MUJOCO_ORACLE=OFF > "$build/configure.log"
targets=(rnsim)
python=0
if grep -q '^RNSIM_PYTHON:BOOL=ON' "$build/CMakeCache.txt"; then targets+=(_rnsim); python=1; fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}" > "$build/build.log" \
  || { tail -40 "$build/build.log"; fail "building ${targets[*]} failed"; }
"$src/tests/install/consumer_test.sh" "$build" "$src" "$build/consumer_test" "$cxx"
p=$build/consumer_test/moved

# exported: rnsim's names only ('T rnsim::...', 'V typeinfo for rnsim::...'), and Eigen's allocation-check
# flag (cmake/rnsim_exports.map: one copy for all libraries); the glue of the
# private SUNDIALS headers only as rnsim::detail
own='^(rnsim::|typeinfo for rnsim::|typeinfo name for rnsim::|vtable for rnsim::|VTT for rnsim::|guard variable for rnsim::|(guard variable for )?Eigen::internal::is_malloc_allowed_impl)'
for lib in "$p"/lib/librnsim_*.so; do
  name=$(basename "$lib")
  runpath=$(readelf -d "$lib" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
  nm -DC --defined-only "$lib" | grep -E ' [A-Za-z] ' | sed -E 's/^[0-9a-f]* [A-Za-z] //' > "$build/$name.symbols"
  all=$(wc -l < "$build/$name.symbols")
  outside=$(grep -Ev "$own" "$build/$name.symbols" || true)
  [[ -z $outside ]] || fail "$name exports $(wc -l <<< "$outside") symbols outside rnsim::, e.g. $(head -3 <<< "$outside" | tr '\n' ';')"
  glued=$(grep -E "^rnsim::(sundials_compat|sundials_raii|installSerialKernels)" "$build/$name.symbols" || true)
  [[ -z $glued ]] || fail "$name exports SUNDIALS glue outside rnsim::detail: $(head -3 <<< "$glued" | tr '\n' ';')"
  # rnsim::testing (the HDF5 layer's fault injection) is no library's API but the binary's I/O
  if [[ $name != librnsim_io.so ]] && grep -q '^rnsim::testing::' "$build/$name.symbols"; then
    fail "$name exports rnsim::testing"
  fi
  detail=$(grep -c 'rnsim::detail::' "$build/$name.symbols" || true)
  echo "$name: RUNPATH '$runpath', $all exported symbols, all rnsim's; $detail in rnsim::detail"
done
echo "bin/rnsim: RUNPATH '$(readelf -d "$p/bin/rnsim" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')'"

# the module: linked to the installed shared libraries (NEEDED), found by a relative RUNPATH
if [[ $python == 1 ]]; then
  module=$(find "$p/lib" -name '_rnsim*.so')
  [[ -n $module ]] || fail "no installed Python module _rnsim*.so under $p/lib"
  needed=$(readelf -d "$module" | sed -n 's/.*(NEEDED).*\[\(librnsim_[a-z]*\.so\)\]/\1/p' | tr '\n' ' ')
  [[ $needed == *librnsim_planning.so* ]] || fail "$module is not linked to librnsim_planning.so (NEEDED: $needed)"
  mrunpath=$(readelf -d "$module" | sed -n 's/.*R\(UN\)\{0,1\}PATH).*\[\(.*\)\]/\2/p')
  [[ $mrunpath == '$ORIGIN'* && $mrunpath != *"$build"* ]] || fail "$module: RUNPATH '$mrunpath' is not relative to \$ORIGIN"
  echo "$(basename "$module"): RUNPATH '$mrunpath', NEEDED $needed(imported from the moved prefix by consumer_test.sh)"
fi
echo "shared_check: passed"
