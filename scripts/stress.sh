#!/usr/bin/env bash
# Runs rnsim on inputs that stress its limits and prints, per case, the exit status (and the one
# it should have), the peak memory (maximum resident set size), the wall time and the size of
# what was written: long plans (memory must not grow with the number of samples: they are
# streamed to the file), runs whose sample count passes --max-samples (refused before they
# start), a simulation whose gains make it crawl (ended by --max-wall-seconds), and a full disk
# (a 64 KiB tmpfs: needs root and permission to mount, skipped otherwise). Exits 1 when a case
# ends otherwise than it should, or when the long plan's peak memory (10x the samples with
# --quick, 100x without) is not within 1.5x + 20 MB of the short one's. simulate reads the whole
# plan into memory: its peak grows with the plan's size (bounded by the plan's --max-samples).
#
# usage: scripts/stress.sh [--quick] [RNSIM_BINARY]
#   --quick   smaller cases (seconds, not minutes; the test suite runs this)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
quick=0
if [[ ${1:-} == --quick ]]; then quick=1; shift; fi
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
rnsim=${1:-$here/build/rnsim}
[[ -x $rnsim ]] || { echo "stress.sh: $rnsim: no rnsim binary (build with scripts/build.sh)" >&2; exit 2; }
py=/usr/bin/python3
cfg=$here/models/examples/paper_plan.yaml
work=$(mktemp -d "${TMPDIR:-/tmp}/rnsim-stress.XXXXXX")
mounted=""
cleanup() {
  [[ -n $mounted ]] && umount "$mounted" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

if ((quick)); then long_tf=1000 budget=2; else long_tf=10000 budget=10; fi
short_tf=100
times=$((long_tf / short_tf))

# measure NAME EXPECTED_EXIT OUT CMD...: runs CMD, prints one row; the peak resident set size is
# the child's (getrusage), the size that of OUT if it exists
failures=0
declare -A peak_kb
printf '%-34s %6s %9s %12s %9s %10s  %s\n' case exit expected "peak MB" "wall s" "out MB" outcome
measure() {
  local name=$1 expected=$2 out=$3
  shift 3
  local row
  row=$("$py" - "$@" <<'EOF'
import resource, subprocess, sys, time
t0 = time.monotonic()
p = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
wall = time.monotonic() - t0
peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss  # KiB on Linux
err = p.stderr.decode(errors="replace").strip().splitlines()
print(p.returncode, peak, "%.2f" % wall, len(err), (err[-1] if err else "").replace("\t", " "), sep="\t")
EOF
)
  local code kb wall lines last
  IFS=$'\t' read -r code kb wall lines last <<<"$row"
  peak_kb[$name]=$kb
  local size="-"
  [[ -e $out ]] && size=$(awk -v b="$(stat -c %s "$out")" 'BEGIN { printf "%.1f", b / 1048576 }')
  local outcome=ok
  if [[ $code != "$expected" ]]; then
    outcome="UNEXPECTED"
  elif [[ $code == 2 || $code == 1 ]] && { [[ $lines != 1 ]] || [[ -e $out ]]; }; then
    outcome="UNEXPECTED (a failure must be one line with nothing written)"
  fi
  [[ $outcome == ok ]] || failures=$((failures + 1))
  printf '%-34s %6s %9s %12.1f %9s %10s  %s\n' "$name" "$code" "$expected" "$(awk -v k="$kb" 'BEGIN { print k / 1024 }')" \
    "$wall" "$size" "$outcome${last:+: $last}"
}

plan=("$rnsim" plan --config "$cfg" --max-segments 1 --force)
# exit 3: the goal is not reached in one segment (the paper's arbitrary goal), the file is written
measure "plan tf $short_tf s" 3 "$work/short.h5" "${plan[@]}" --tf "$short_tf" --out "$work/short.h5"
measure "plan tf $long_tf s (${times}x the samples)" 3 "$work/long.h5" "${plan[@]}" --tf "$long_tf" --out "$work/long.h5"
measure "plan tf 1e6 s (2e7 samples)" 2 "$work/huge.h5" "${plan[@]}" --tf 1e6 --out "$work/huge.h5"
measure "plan sample-dt 1e-6 s" 2 "$work/fine.h5" "${plan[@]}" --sample-dt 1e-6 --out "$work/fine.h5"
measure "plan tf 1e308 s" 2 "$work/inf.h5" "${plan[@]}" --tf 1e308 --out "$work/inf.h5"
measure "simulate the tf $long_tf s plan" 0 "$work/long_sim.h5" "$rnsim" simulate --plan "$work/long.h5" \
  --out "$work/long_sim.h5" --force
# kp 1e8 without damping on the 10 s plan: an oscillation of ~1e4 rad/s to resolve (minutes)
measure "plan tf 10 s" 3 "$work/ten.h5" "${plan[@]}" --out "$work/ten.h5"
measure "simulate kp 1e8, budget $budget s" 1 "$work/crawl.h5" "$rnsim" simulate --plan "$work/ten.h5" \
  --out "$work/crawl.h5" --kp 1e8 --max-wall-seconds "$budget"

# a full filesystem
if [[ $(id -u) == 0 ]] && mkdir -p "$work/full" && mount -t tmpfs -o size=64k tmpfs "$work/full" 2>/dev/null; then
  mounted=$work/full
  measure "plan onto a full 64 KiB tmpfs" 2 "$work/full/plan.h5" "${plan[@]}" --out "$work/full/plan.h5"
  left=$(ls -A "$work/full")
  if [[ -n $left ]]; then
    echo "  UNEXPECTED: the full filesystem holds $left"
    failures=$((failures + 1))
  fi
else
  echo "plan onto a full 64 KiB tmpfs      skipped: mounting a tmpfs needs root and permission to mount"
fi

# memory must not follow the number of samples
short_kb=${peak_kb["plan tf $short_tf s"]}
long_kb=${peak_kb["plan tf $long_tf s (${times}x the samples)"]}
if awk -v s="$short_kb" -v l="$long_kb" 'BEGIN { exit !(l <= 1.5 * s + 20480) }'; then
  echo "peak memory: the plan with ${times}x the samples took $(awk -v s="$short_kb" -v l="$long_kb" 'BEGIN { printf "%.2f", l / s }')x the short one's (streamed)"
else
  echo "UNEXPECTED: the plan with ${times}x the samples took ${long_kb} KiB against ${short_kb} KiB"
  failures=$((failures + 1))
fi
if ((failures)); then
  echo "stress.sh: $failures case(s) ended otherwise than they should" >&2
  exit 1
fi
echo "stress.sh: every case ended as it should"
