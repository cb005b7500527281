#!/usr/bin/env bash
# Joint limits in the null space: how many of 30 random plans on the Talos-like humanoid
# (models/examples/humanoid_limits.urdf, 18 joints with tight limits) end at a joint limit,
# without the limit term (--limit-gain 0, the paper's method) and with it (--limit-gain K,
# --limit-band B), while the base attitude stays put.
#   bench/limit_avoidance.sh [BUILD_DIR]        (default: build; runs BUILD_DIR/rnsim)
# 30 start/goal pairs are drawn once, with a fixed seed, uniformly within the middle 90% of
# each joint's limits (joint order and limits from `rnsim inspect --json`). Joints of an RNS
# block with an empty null space (the 2-joint head under per-arm angular RNS: rank 2 = 2
# joints, it cannot move reactionlessly) get goal = start: a goal they can never reach would
# only dominate the max-abs goal error and the stall test. Every pair is planned with
#   rnsim plan --model M --q0 .. --qf .. --tf 5 --max-segments 20 --limit-gain K --limit-band B
# (K = 0 once; then each (K, B) of CONFIGS below). Prints one row per (K, B): how
# many of the 30 runs end with each stop_reason, the median final goal error (max-abs, rad),
# the max attitude deviation over the 30 runs (rad), the median number of segments, the median
# null_space_fraction at the end (|P e|/|e|: near 0 when the error left is in the row space of
# the coupling, the Extended-RNS stall), how many runs end with some joint inside its band (the
# outer B of its half-range; B = 0.2 for K = 0), and, for the runs ending at a limit, which
# joints hit it (name without _joint; - lower, + upper limit).
# Exit status 3 of a plan (finished short of the goal) is normal; 2 (bad input) aborts; 1 (the
# integrator gave up) is counted in the `exit1` column and makes the script exit 1 at the end.
# Outputs go to a temporary directory, removed at the end. Two plans run at a time (2 cores).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}       # a relative BUILD_DIR is taken from the current directory
[[ $build = /* ]] || build=$PWD/$build
rnsim=$build/rnsim
[[ -x $rnsim ]] || { echo "limit_avoidance.sh: $rnsim: no such executable" >&2; exit 2; }
py=/usr/bin/python3
model=models/examples/humanoid_limits.urdf
seed=20261216
pairs=30
# (K, B) runs after K = 0: the gains at the default band, then the bands at the larger gains;
# CONFIGS="K:B K:B ..." in the environment replaces the list (K = 0 is always run first)
CONFIGS=${CONFIGS:-"1:0.2 3:0.2 10:0.2 30:0.2 100:0.2 10:0.1 30:0.1 100:0.1 10:0.3 30:0.3 100:0.3 10:0.4 30:0.4 100:0.4"}
tmp=$(mktemp -d /tmp/rnsim-limits-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$here"

"$rnsim" inspect --model "$model" --json > "$tmp/inspect.json"
# the pairs: one line per pair, "q0 qf" (comma-separated lists)
"$py" - "$tmp/inspect.json" "$seed" "$pairs" > "$tmp/pairs.txt" <<'EOF'
import json, random, sys
d = json.load(open(sys.argv[1]))
rng = random.Random(int(sys.argv[2]))
lim = d["joint_limits"]
frozen = set()
for arm in d["arms"]:
    if arm["rns_block"]["angular"]["frozen"]:
        frozen.update(d["joints"].index(j) if isinstance(j, str) else j for j in arm["joints"])
def draw():
    return [rng.uniform(l["lower"] + 0.05 * (l["upper"] - l["lower"]),
                        l["upper"] - 0.05 * (l["upper"] - l["lower"])) for l in lim]
for _ in range(int(sys.argv[3])):
    q0, qf = draw(), draw()
    qf = [q0[j] if j in frozen else qf[j] for j in range(len(q0))]
    print(",".join(f"{x:.6f}" for x in q0), ",".join(f"{x:.6f}" for x in qf))
EOF

configs=("0 0.2")
for kb in $CONFIGS; do configs+=("${kb%%:*} ${kb#*:}"); done

"$py" - header <<'EOF'
print(f"{'limit_gain':>10} {'band':>5} {'joint_limit':>11} {'goal_reached':>12} {'stalled':>7} "
      f"{'singular':>8} {'max_segments':>12} {'other':>5} {'exit1':>5} {'median_goal_err':>15} "
      f"{'max_att_dev':>11} {'median_segments':>15} {'median_null_frac':>16} {'in_band':>7}  joints at the limit (runs)")
EOF
run_lane() {  # lane k b: plans the pairs i with i % 2 == lane; per pair writes rc_i, summary_i.json, stderr_i
  local lane=$1 k=$2 b=$3 i=0 q0 qf
  while read -r q0 qf; do
    i=$((i + 1))
    (( i % 2 == lane )) || continue
    local rc=0
    "$rnsim" plan --model "$model" --q0="$q0" --qf="$qf" --tf 5 --max-segments 20 \
      --limit-gain "$k" --limit-band "$b" --out "$tmp/run_$i.h5" --force > "$tmp/summary_$i.json" 2> "$tmp/stderr_$i" || rc=$?
    echo "$rc" > "$tmp/rc_$i"
  done < "$tmp/pairs.txt"
}
failures=0
for cfg in "${configs[@]}"; do
  read -r k b <<< "$cfg"
  run_lane 0 "$k" "$b" & lane0=$!   # two lanes: 2 cores
  run_lane 1 "$k" "$b" & lane1=$!
  wait "$lane0" "$lane1"
  : > "$tmp/summaries.txt"
  for ((i = 1; i <= pairs; i++)); do
    rc=$(cat "$tmp/rc_$i")
    cmd="$rnsim plan --model $model --q0=$(sed -n "${i}p" "$tmp/pairs.txt" | cut -d' ' -f1) --qf=$(sed -n "${i}p" "$tmp/pairs.txt" | cut -d' ' -f2) --tf 5 --max-segments 20 --limit-gain $k --limit-band $b --out X.h5"
    case $rc in
      0|3) echo "$i $(tr -d '\n' < "$tmp/summary_$i.json")" >> "$tmp/summaries.txt" ;;
      2) echo "limit_avoidance.sh: bad input (exit 2) for pair $i, K=$k, B=$b: $(head -n 1 "$tmp/stderr_$i")" >&2
         echo "  $cmd" >&2
         exit 2 ;;
      *) failures=$((failures + 1))
         echo "$i EXIT$rc" >> "$tmp/summaries.txt"
         echo "limit_avoidance.sh: exit $rc for pair $i, K=$k, B=$b: $(head -n 1 "$tmp/stderr_$i")" >&2
         echo "  $cmd" >&2 ;;
    esac
  done
  "$py" - "$tmp" "$k" "$b" <<'EOF'
import collections, json, os, statistics, sys
import h5py, numpy as np
tmp, k, b = sys.argv[1], sys.argv[2], sys.argv[3]
count = collections.Counter()
errs, att, segs, nullf, at_limit = [], [], [], [], collections.Counter()
in_band = 0
for line in open(f"{tmp}/summaries.txt"):
    i, rest = line.split(" ", 1)
    if rest.startswith("EXIT"):
        count["exit1"] += 1
        continue
    s = json.loads(rest)
    last_ok = i
    count[s["stop_reason"]] += 1
    errs.append(s["goal_error"])
    att.append(s["max_attitude_deviation"])
    segs.append(s["segments"])
    nullf.append(s["null_space_fraction"])
    with h5py.File(f"{tmp}/run_{i}.h5", "r") as f:
        q = f["/trajectory/joint_position"][-1]
        lo, hi = f["/model/lower_limit"][:], f["/model/upper_limit"][:]
        names = [n.decode() if isinstance(n, bytes) else n for n in f["/model/joint_names"][:]]
    m = np.minimum(q - lo, hi - q)
    if np.any(m < float(b) * 0.5 * (hi - lo)):  # some joint ends inside its band (B = 0.2 for K = 0)
        in_band += 1
    if s["stop_reason"] == "joint_limit":  # which joint: the one nearest its limit at the end
        j = int(np.argmin(m))
        at_limit[names[j].replace("_joint", "") + ("-" if q[j] - lo[j] < hi[j] - q[j] else "+")] += 1
if not os.path.exists(f"{tmp}/revision") and errs:  # the binary's revision, from a file it wrote
    with h5py.File(f"{tmp}/run_{last_ok}.h5", "r") as f:
        open(f"{tmp}/revision", "w").write(str(f.attrs["git_revision"]))
known = ("joint_limit", "goal_reached", "stalled", "singular", "max_segments")
other = sum(v for key, v in count.items() if key not in known + ("exit1",))
joints = ", ".join(f"{n} {c}" for n, c in sorted(at_limit.items(), key=lambda x: (-x[1], x[0])))
med = f"{statistics.median(errs):.3g}" if errs else "-"
mx = f"{max(att):.3g}" if att else "-"
ms = f"{statistics.median(segs):g}" if segs else "-"
mn = f"{statistics.median(nullf):.3g}" if nullf else "-"
print(f"{k:>10} {(b if float(k) > 0 else '-'):>5} {count['joint_limit']:>11} {count['goal_reached']:>12} "
      f"{count['stalled']:>7} {count['singular']:>8} {count['max_segments']:>12} {other:>5} "
      f"{count['exit1']:>5} {med:>15} {mx:>11} {ms:>15} {mn:>16} {in_band:>7}  {joints}", flush=True)
EOF
  rm -f "$tmp"/run_*.h5 "$tmp"/rc_* "$tmp"/summary_* "$tmp"/stderr_*
done
echo "$pairs pairs, seed $seed, middle 90% of each joint's range; tf 5 s, max 20 segments; git revision of $rnsim: $(cat "$tmp/revision" 2>/dev/null || echo '?')"
[[ $failures -eq 0 ]] || { echo "limit_avoidance.sh: $failures run(s) exited with status 1" >&2; exit 1; }
