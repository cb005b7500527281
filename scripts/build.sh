#!/usr/bin/env bash
# Configures and builds rnsim (Release) in build/. Used by run-main.sh and test.sh.
# RNSIM_TARGET: build only this target (run-main.sh builds only the rnsim binary; default: all,
# every test and benchmark). Arguments go to the configure step.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$here/build" -j "$jobs" ${RNSIM_TARGET:+--target "$RNSIM_TARGET"}
