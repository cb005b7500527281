#!/usr/bin/env bash
# The install, as a user meets it: `cmake --install BUILD --prefix P`, the prefix then moved
# elsewhere (relocatable), no build or source path in any installed text file nor the build path
# in a binary's RUNPATH, every installed header's rnsim includes installed too, then examples/consumer
# configured (find_package(rnsim 0.2)) and built from a clean directory against the moved prefix,
# and also compiled with pkg-config's flags alone. Both consumers' summaries must equal, field
# by field and bit for bit, the JSON summary of the installed `rnsim plan` run on the installed
# example config, and the installed plot_run.py's maximum attitude deviation read from that
# run's file must equal the summary's: the library, binary, models, configs and scripts agree.
# usage: consumer_test.sh BUILD_DIR SOURCE_DIR WORK_DIR [CXX]
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd); work=$3; cxx=${4:-c++}
fail() { echo "consumer_test: $*" >&2; exit 1; }

rm -rf "$work"; mkdir -p "$work"; work=$(cd "$work" && pwd)
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
mv "$work/prefix" "$work/moved"; p=$work/moved

# relocatable: no installed text file names the build or the source tree, no binary's RUNPATH
# the build tree (debug information may name both: it is not what finds files)
if grep -rlIF -e "$build" -e "$src/" "$p" > "$work/tree_paths.txt"; then
  fail "installed files name the build or source directory: $(tr '\n' ' ' < "$work/tree_paths.txt")"
fi
for elf in "$p"/bin/* "$p"/lib/*.so*; do
  [[ -f $elf ]] || continue
  if readelf -d "$elf" | grep -E 'R(UN)?PATH' | grep -qF "$build"; then
    fail "$elf: its RUNPATH names the build directory: $(readelf -d "$elf" | grep -E 'R(UN)?PATH')"
  fi
done
# the public headers are closed under their includes ("dir/x.hpp" is rnsim's own)
inc=$p/include/rnsim
[[ -f $inc/planning/planner.hpp ]] || fail "planning/planner.hpp not installed under include/rnsim"
while IFS= read -r line; do
  h=${line%%:*}; dep=$(sed -E 's/.*#include "([^"]+)".*/\1/' <<< "${line#*:}")
  [[ -f $inc/$dep ]] || fail "installed ${h#"$inc"/} includes $dep, which is not installed (cmake/install.cmake lists the public headers)"
done < <(grep -rH '^#include "' "$inc")

# the CMake consumer, from a clean directory, against the moved prefix only
cmake -S "$src/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$p" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" > "$work/consumer_configure.log" \
  || { cat "$work/consumer_configure.log"; fail "configuring examples/consumer against $p failed"; }
cmake --build "$work/consumer" > "$work/consumer_build.log" \
  || { cat "$work/consumer_build.log"; fail "building examples/consumer failed"; }
# the pkg-config consumer: the same main, rnsim.pc's flags only
export PKG_CONFIG_PATH
PKG_CONFIG_PATH=$(dirname "$(find "$p" -name rnsim.pc)")
pc_flags=$(pkg-config --cflags --libs rnsim) || fail "pkg-config --cflags --libs rnsim failed"
pc_libdir=$(pkg-config --variable=libdir rnsim)
# shellcheck disable=SC2086
"$cxx" -std=c++17 -O2 "$src/examples/consumer/main.cpp" -o "$work/consumer_pc" \
       -DRNSIM_CONSUMER_MODEL="\"$p/share/rnsim/models/paper_dual6dof.urdf\"" $pc_flags -Wl,-rpath,"$pc_libdir" \
  || fail "compiling examples/consumer/main.cpp with pkg-config's flags ($pc_flags) failed"

run() {  # exit 0 (goal reached) or 3 (not reached) are both results; anything else fails
  local rc=0; "$@" > "$work/out.json" || rc=$?
  [[ $rc == 0 || $rc == 3 ]] || fail "$* exited $rc"
  cat "$work/out.json"
}
run "$work/consumer/rnsim_consumer" > "$work/consumer.json"
run "$work/consumer_pc" > "$work/consumer_pc.json"
run "$p/bin/rnsim" plan --config "$p/share/rnsim/models/examples/paper_plan.yaml" --out "$work/plan.h5" > "$work/cli.json"
# an installed report script, from its installed folder (it imports rnsim_h5script.py beside it)
/usr/bin/python3 "$p/share/rnsim/scripts/plot_run.py" "$work/plan.h5" --out "$work/figures" > "$work/plot_run.txt" \
  || { cat "$work/plot_run.txt"; fail "the installed share/rnsim/scripts/plot_run.py failed on the installed rnsim's plan"; }
[[ -s $work/figures/joint_position.png ]] || fail "plot_run.py wrote no figures/joint_position.png"
/usr/bin/python3 - "$work" <<'PY'
import json, re, sys
w = sys.argv[1]
cli = json.load(open(f"{w}/cli.json"))
# plot_run.py reads the file with h5py: its maximum must be the summary's, to the bit
m = re.search(r"max base attitude deviation: (\S+) rad", open(f"{w}/plot_run.txt").read())
if not m or float(m.group(1)) != cli["max_attitude_deviation"]:
    sys.exit(f"consumer_test: plot_run.py's max attitude deviation {m and m.group(1)} is not the summary's "
             f"{cli['max_attitude_deviation']!r}")
for name in ("consumer.json", "consumer_pc.json"):
    mine = json.load(open(f"{w}/{name}"))
    diff = {k: (v, cli.get(k)) for k, v in mine.items() if cli.get(k) != v}
    if diff:
        sys.exit(f"consumer_test: {name} differs from rnsim plan's summary (consumer, cli): {diff}")
    print(f"{name}: {len(mine)} fields equal to rnsim plan's summary: {mine}")
PY

# the Python module, when the build has it (RNSIM_PYTHON): imported from the moved prefix's
# site-packages only, it reads the installed rnsim's plan file back with that run's summary (every
# key the CLI printed, the same value; out is the file)
pydir=$p/lib/python3/dist-packages
if [[ -d $pydir/rnsim ]]; then
  PYTHONPATH=$pydir /usr/bin/python3 - "$work" "$p" <<'PY' || fail "import rnsim from $pydir failed"
import json, os, sys
w, p = sys.argv[1:]
import rnsim
if not os.path.realpath(rnsim.__file__).startswith(os.path.realpath(p)):
    sys.exit(f"consumer_test: rnsim imported from {rnsim.__file__}, not from the installed prefix {p}")
cli = json.load(open(f"{w}/cli.json"))
plan = rnsim.load(f"{w}/plan.h5")
if sorted(plan.summary) != sorted(cli):
    sys.exit(f"consumer_test: the installed rnsim module's summary keys {sorted(plan.summary)} are not the CLI's {sorted(cli)}")
for k in cli:
    if k != "out" and plan.summary[k] != cli[k]:
        sys.exit(f"consumer_test: the installed rnsim module reads {k} = {plan.summary[k]!r}, the summary says {cli[k]!r}")
model = rnsim.Model.from_urdf(f"{p}/share/rnsim/models/paper_dual6dof.urdf")
print(f"import rnsim from the prefix: {rnsim.__file__}; {model!r}; plan file read back: {plan!r}")
PY
fi
