#!/usr/bin/env bash
# The main job, from a fresh Debian 12: install what is missing, build, and run the paper's
# dual-arm reactionless experiment (HDF5 files, figures and a summary table in out/paper/).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/install-deps.sh"
# only the rnsim binary: the tests and benchmarks are test.sh's
RNSIM_TARGET=rnsim "$here/scripts/build.sh"
"$here/scripts/paper_experiment.sh" "$here/out/paper" "$here/build/rnsim"
echo "run-main: results in $here/out/paper (summary.md, fig*.png, *.h5); tables refreshed in docs/results.md and README.md"
