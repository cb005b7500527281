#!/usr/bin/env bash
# Cases per second of `rnsim sweep` on 1 and 2 cores: threads (--threads 1, 2) against MPI ranks
# (mpirun -np 1, 2; one thread per rank), on bench/sweep_scaling.yaml (1000 cases: the first 250
# pairs of experiments/sweeps/paper_random_pairs.yaml, planned four ways) or another sweep file.
#   bench/sweep_scaling.sh [BUILD_DIR [ROUNDS [SWEEP.yaml]]]   (default: build, 5, the bench sweep)
# Each round runs the four configurations once, in an order rotated from round to round
# (interleaved: a slower spell of the shared machine hits all four alike), pinned with taskset to
# core 0 (1 thread, 1 rank) or cores 0-1 (2 threads, 2 ranks; mpirun --bind-to none, so that
# both are pinned the same way). For each it records the summary's cases_per_second (cases over
# the sweep's own wall time: from its start on rank 0 to the results file written; MPI start-up
# and the reading and checking of the file before it are outside), the whole command's wall time
# (start-up included) and its CPU time (all ranks: /usr/bin/time of mpirun). Prints the medians
# and the best over the rounds, cases per second per core, how many cores the command kept busy
# (CPU over wall time: well under 2 for a 2-core run means other work took the cores), cases per
# CPU second (what the splitting costs in CPU, whatever else runs), and the ratios 2 cores /
# 1 core for threads and for ranks (goal >= 1.8) and ranks / threads.
# Results go to a temporary folder under /dev/shm (or /tmp), removed at the end.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[[ $build = /* ]] || build=$PWD/$build
rounds=${2:-5}
sweep=${3:-$here/bench/sweep_scaling.yaml}
rnsim=$build/rnsim
[[ -x $rnsim ]] || { echo "sweep_scaling.sh: $rnsim: no such executable" >&2; exit 2; }
command -v mpirun > /dev/null || { echo "sweep_scaling.sh: no mpirun (openmpi-bin)" >&2; exit 2; }
# OpenMPI refuses to run as root without these (for this script's mpirun only)
mpienv=()
[[ $(id -u) -ne 0 ]] || mpienv=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
base=/dev/shm
[[ -d $base && -w $base ]] || base=/tmp
tmp=$(mktemp -d "$base/rnsim-sweep-scaling-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

names=(threads1 threads2 ranks1 ranks2)
run_config() {  # configuration, results file: runs it pinned, the JSON summary on stdout; the
  # whole command's wall, user and system seconds (its ranks included) in $tmp/time
  local out=$2 timed=(/usr/bin/time -f "%e %U %S" -o "$tmp/time")
  case $1 in
    threads1) "${timed[@]}" taskset -c 0 "$rnsim" sweep "$sweep" --threads 1 --out "$out" --force ;;
    threads2) "${timed[@]}" taskset -c 0,1 "$rnsim" sweep "$sweep" --threads 2 --out "$out" --force ;;
    ranks1) "${timed[@]}" taskset -c 0 "${mpienv[@]}" mpirun -q -np 1 --bind-to none "$rnsim" sweep "$sweep" --threads 1 --out "$out" --force ;;
    ranks2) "${timed[@]}" taskset -c 0,1 "${mpienv[@]}" mpirun -q -np 2 --bind-to none "$rnsim" sweep "$sweep" --threads 1 --out "$out" --force ;;
  esac
}
echo "sweep: $sweep ($("$rnsim" sweep "$sweep" --dry-run | head -n 1)), $rounds rounds, rnsim: $rnsim"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 0; r < rounds; ++r)); do
  for ((k = 0; k < 4; ++k)); do
    name=${names[$(((k + r) % 4))]}
    out=$tmp/$name.h5
    run_config "$name" "$out" > "$tmp/summary.json" 2> "$tmp/stderr" || { cat "$tmp/stderr" >&2; exit 1; }
    /usr/bin/python3 - "$tmp/summary.json" "$name" "$tmp/time" >> "$tmp/runs.txt" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
wall, user, system = map(float, open(sys.argv[3]).read().split()[-3:])
print(sys.argv[2], s["cases"], s["cases_per_second"], wall, user + system)
EOF
    rm -f "$out"
  done
  echo "round $((r + 1)) of $rounds done" >&2
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$tmp/runs.txt" <<'EOF'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    name, cases, rate, wall, cpu = line.split()
    runs.setdefault(name, []).append((int(cases), float(rate), float(wall), float(cpu)))
names = ("threads1", "threads2", "ranks1", "ranks2")
cores = {"threads1": 1, "threads2": 2, "ranks1": 1, "ranks2": 2}
label = {"threads1": "1 thread (taskset -c 0)", "threads2": "2 threads (taskset -c 0,1)",
         "ranks1": "mpirun -np 1 (taskset -c 0)", "ranks2": "mpirun -np 2 (taskset -c 0,1)"}
n = len(runs["threads1"])
print(f"cases/s: the summary's (median and best of {n}), per core (median), the whole command's (median);")
print("cores busy: the command's CPU seconds (all ranks) over its wall time; per CPU s: cases per CPU")
print("second of the whole command (medians; other work on the cores does not lower it)")
print(f"{'configuration':<31} {'median':>7} {'best':>7} {'per core':>9} {'command':>8} {'cores busy':>11} {'per CPU s':>10}   each round")
med, best, per_cpu = {}, {}, {}
for name in names:
    rates = [r for _, r, _, _ in runs[name]]
    med[name], best[name] = statistics.median(rates), max(rates)
    cases = runs[name][0][0]
    command = statistics.median(cases / w for _, _, w, _ in runs[name])
    busy = statistics.median(c / w for _, _, w, c in runs[name])
    per_cpu[name] = statistics.median(n / c for n, _, _, c in runs[name])
    print(f"{label[name]:<31} {med[name]:7.1f} {best[name]:7.1f} {med[name] / cores[name]:9.1f} {command:8.1f} {busy:11.2f} "
          f"{per_cpu[name]:10.1f}   " + " ".join(f"{r:.0f}" for r in rates))
def ratio(a, b, what, goal=None):
    r, rb = med[a] / med[b], best[a] / best[b]
    tail = "" if goal is None else f"   goal >= {goal}: {'met' if r >= goal else 'NOT met'} (best: {'met' if rb >= goal else 'NOT met'})"
    print(f"ratio {what}: {r:.2f} of the medians, {rb:.2f} of the best{tail}")
ratio("threads2", "threads1", "2 threads / 1 thread", 1.8)
ratio("ranks2", "ranks1", "2 ranks / 1 rank", 1.8)
ratio("ranks2", "threads2", "2 ranks / 2 threads")
print(f"cases per CPU second, 2 cores / 1 core: threads {per_cpu['threads2'] / per_cpu['threads1']:.2f}, "
      f"ranks {per_cpu['ranks2'] / per_cpu['ranks1']:.2f} (1: no CPU spent on the splitting)")
EOF
