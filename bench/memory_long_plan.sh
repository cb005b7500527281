#!/usr/bin/env bash
# Peak memory (max RSS) of `rnsim plan` against the number of samples it writes: the paper plan
# (models/examples/paper_plan.yaml), one segment, sampled every 0.01 s, tf = 10, 100, 1000 and
# 10000 s (10^3 ... 10^6 samples). Samples are streamed to the file, so the peak should not grow
# with their number beyond HDF5's bounded caches. Prints one line per run and the ratio of each
# peak to the smallest run's, measured in this one run. Optionally a second binary (e.g. an
# older build) is measured the same way, interleaved, for comparison.
#   bench/memory_long_plan.sh [RNSIM [BASELINE_RNSIM]]     (default: build/rnsim)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
rnsim=${1:-$here/build/rnsim}
baseline=${2:-}
tmp=$(mktemp -d /tmp/rnsim-memory-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$here"
peak() {  # binary tf -> "maxrss_kB samples"
  /usr/bin/time -f "%M" -o "$tmp/rss" "$1" plan --config models/examples/paper_plan.yaml \
    --max-segments 1 --tf "$2" --sample-dt 0.01 --out "$tmp/plan.h5" > "$tmp/summary.json" || true
  samples=$(/usr/bin/python3 -c "import json,sys; print(json.load(open('$tmp/summary.json'))['samples'])")
  rm -f "$tmp/plan.h5"
  echo "$(tail -n 1 "$tmp/rss") $samples"  # (time also notes the exit status 3 of a plan that stops short)
}
printf '%-10s %8s %10s %14s %8s\n' binary tf samples max_rss_MiB ratio
declare -A first
for tf in 10 100 1000 10000; do
  for which in rnsim baseline; do
    bin=$rnsim
    [[ $which == baseline ]] && { [[ -n $baseline ]] || continue; bin=$baseline; }
    read -r kb samples < <(peak "$bin" "$tf")
    [[ -n ${first[$which]:-} ]] || first[$which]=$kb
    awk -v w="$which" -v tf="$tf" -v s="$samples" -v kb="$kb" -v f="${first[$which]}" \
      'BEGIN { printf "%-10s %8s %10s %14.1f %8.2f\n", w, tf, s, kb / 1024, kb / f }'
  done
done
