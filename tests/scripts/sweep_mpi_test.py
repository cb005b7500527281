#!/usr/bin/python3
"""`mpirun -np 2 rnsim sweep` against the threaded `rnsim sweep --threads 2` (ctest sweep_mpi).

usage: /usr/bin/python3 tests/scripts/sweep_mpi_test.py RNSIM_BINARY MPIEXEC SOURCE_DIR

Runs tests/cli/sweep_mpi.yaml (200 cases on the paper model) in a temporary folder:
* threaded with 2 threads, and under `mpirun -np 2`: both exit 0; the MPI run prints one JSON
  summary (rank 0 only) with "ranks": 2; every column of /cases equal bit for bit but
  wall_seconds and worker, the root attributes and /sweep equal; both ranks ran cases (worker
  10000 r + t).
* --keep-trajectories (tests/cli/sweep_report_small.yaml, 32 cases): rank 1 writes its cases'
  plan files into rank 0's folder; /trajectories equal to the threaded run's.
* resume: the MPI run killed with SIGKILL, once the journal holds some rows, first at rank 1
  (a worker: mpirun then ends the job), then at rank 0 (the writer); after each kill the results
  file is absent or a whole snapshot (complete = false) whose rows equal the threaded run's; the
  same command then resumes from the journal and its table equals the threaded one.
* bad input under mpirun: a sweep with a bad case exits 2 with exactly the one line of the
  threaded run (printed once) and leaves the same files as it; `rnsim inspect` under 2 ranks is
  refused with one line, exit 2. A rank 1 that reads another sweep (other samples) or a bad one
  (mpirun's MPMD form) ends the run with status 2 and one line naming it, printed by rank 0.
Needs OMPI_ALLOW_RUN_AS_ROOT=1 and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 when run as root (the ctest
sets them). Prints one line per failed check; exit status 1 if any failed.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

IGNORED = {"wall_seconds", "worker"}  # differ between runs by design
WORKER_STRIDE = 10000                 # worker = 10000 rank + thread

from checks import check, failures  # tests/scripts/checks.py


TOTAL_CASES = 200  # of tests/cli/sweep_mpi.yaml


def rnsim_lines(stderr):
    """The lines of stderr that rnsim wrote: without hwloc's, which OpenMPI's hardware discovery
    prints where /sys has no CPU topology (a container: "[hwloc/linux] failed to find sysfs cpu
    topology directory, aborting linux discovery.")."""
    return [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith("[hwloc/")]


def run(cmd, timeout=120):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def read(h5):
    """(/cases as {column: array}, root attributes, /sweep text)."""
    with h5py.File(h5, "r") as f:
        return ({k: ds[()] for k, ds in f["cases"].items()}, dict(f.attrs),
                f["sweep"][()])


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind in "fiub":  # numbers: the bytes, so that -0.0 and NaN payloads count
        return np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()
    return a.tolist() == b.tolist()


def compare_tables(what, got, want, rows=None):
    """got's columns (all, or the rows whose case is in rows) equal want's bit for bit."""
    if not check(set(got) == set(want), f"{what}: columns {sorted(got)}, expected {sorted(want)}"):
        return
    pick = slice(None)
    if rows is not None:
        index = {int(c): i for i, c in enumerate(want["case"])}
        pick = [index[int(c)] for c in got["case"]]
    for k in sorted(set(want) - IGNORED):
        check(same_bits(got[k], want[k][pick]), f"{what}: column {k} differs")


def summary(what, r):
    lines = r.stdout.splitlines()
    if not check(len(lines) == 1, f"{what}: {len(lines)} stdout lines (one JSON summary expected): {r.stdout!r}"):
        return {}
    try:
        return json.loads(lines[0])
    except ValueError:
        check(False, f"{what}: stdout is not JSON: {lines[0]!r}")
        return {}


def journal_rows(path):
    try:
        with open(path, "rb") as f:
            return max(0, f.read().count(b"\n") - 1)  # the header line aside
    except OSError:
        return -1


def rank_pids(launcher_pid):
    """{rank: pid} of the launcher's children (OMPI_COMM_WORLD_RANK in their environment)."""
    out = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            if ppid != launcher_pid:
                continue
            with open(f"/proc/{d}/environ", "rb") as f:
                env = dict(kv.split(b"=", 1) for kv in f.read().split(b"\0") if b"=" in kv)
            if b"OMPI_COMM_WORLD_RANK" in env:
                out[int(env[b"OMPI_COMM_WORLD_RANK"])] = int(d)
        except (OSError, ValueError, IndexError):
            continue
    return out


def killed_run(cmd, out, victim, want):
    """Starts cmd, kills rank `victim` with SIGKILL once the journal holds >= 20 rows; checks
    the aftermath. False when the run ended before it could be killed."""
    journal = out + ".journal"
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    killed = False
    deadline = time.time() + 60
    while p.poll() is None and time.time() < deadline:
        if journal_rows(journal) >= 20:
            pids = rank_pids(p.pid)
            if victim in pids:
                os.kill(pids[victim], signal.SIGKILL)
                killed = True
                break
        time.sleep(0.002)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        check(False, f"kill of rank {victim}: mpirun still running 60 s after the kill")
        return True
    if not killed or journal_rows(journal) >= TOTAL_CASES:
        return False  # ended before it could be killed, or every case had run by the time the kill landed
    what = f"after the kill of rank {victim}"
    print(f"rank {victim} killed with SIGKILL: mpirun exit status {p.returncode}, "
          f"{journal_rows(journal)} rows in the journal, results file "
          f"{'present' if os.path.exists(out) else 'absent'}")
    check(p.returncode != 0, f"{what}: mpirun exited {p.returncode}")
    check(journal_rows(journal) >= 20, f"{what}: the journal has {journal_rows(journal)} rows")
    if os.path.exists(out):  # a snapshot: whole, incomplete, rows equal to the threaded run's
        try:
            t, attrs, _ = read(out)
            check(not attrs["complete"], f"{what}: the results file says complete")
            check(int(attrs["cases_done"]) == len(t["case"]), f"{what}: cases_done {attrs['cases_done']}")
            compare_tables(f"{what}, the snapshot", t, want, rows=True)
        except OSError as e:
            check(False, f"{what}: the results file does not read: {e}")
    if victim != 0:  # rank 0 ended by mpirun's SIGTERM removes its temporary file (SIGKILL cannot)
        leftovers = [f for f in os.listdir(os.path.dirname(out)) if ".part-" in f]
        check(not leftovers, f"{what}: temporary files left: {leftovers}")
    return True


def main():
    rnsim, mpiexec, src = sys.argv[1:4]
    sweep = os.path.join(src, "tests", "cli", "sweep_mpi.yaml")
    mpi = [mpiexec, "-q", "-np", "2", "--oversubscribe", "--bind-to", "none", rnsim]
    tmp = tempfile.mkdtemp(prefix="rnsim-sweep-mpi-")
    try:
        # ---- the threaded run, the reference ----
        ref = os.path.join(tmp, "threads.h5")
        r = run([rnsim, "sweep", sweep, "--out", ref, "--threads", "2"])
        if not check(r.returncode == 0, f"threaded run: exit {r.returncode}: {r.stderr}"):
            return
        check(summary("threaded run", r).get("ranks") == 1, "threaded run: ranks is not 1")
        want, want_attrs, want_sweep = read(ref)
        check(len(want["case"]) == 200, f"threaded run: {len(want['case'])} rows")

        # ---- two ranks ----
        out = os.path.join(tmp, "mpi.h5")
        r = run(mpi + ["sweep", sweep, "--out", out])
        if not check(r.returncode == 0, f"mpirun: exit {r.returncode}: {r.stderr}"):
            return
        s = summary("mpirun", r)
        check(s.get("ranks") == 2 and s.get("cases") == 200, f"mpirun: summary {s}")
        check(not any("rnsim" in ln for ln in rnsim_lines(r.stderr)), f"mpirun: stderr {r.stderr!r}")
        got, attrs, got_sweep = read(out)
        compare_tables("mpirun", got, want)
        for k in ("format", "format_version", "cases", "cases_done", "complete", "sweep_file"):
            check(same_bits(attrs.get(k), want_attrs.get(k)), f"mpirun: root attribute {k}: {attrs.get(k)!r}")
        check(got_sweep == want_sweep, "mpirun: /sweep differs")
        ranks = got["worker"] // WORKER_STRIDE
        n0, n1 = int(np.sum(ranks == 0)), int(np.sum(ranks == 1))
        check(n0 > 0 and n1 > 0 and n0 + n1 == 200, f"mpirun: rank 0 ran {n0} cases, rank 1 {n1}")
        print(f"mpirun -np 2: rank 0 ran {n0} cases, rank 1 {n1}; "
              f"{s.get('cases_per_second', 0):.0f} cases/s (threads: "
              f"{summary('threaded run', run([rnsim, 'sweep', sweep, '--out', ref, '--threads', '2', '--force'])).get('cases_per_second', 0):.0f})")

        # ---- --keep-trajectories: ranks > 0 write their cases' plan files into rank 0's folder ----
        small = os.path.join(src, "tests", "cli", "sweep_report_small.yaml")  # 32 cases
        kept = {}
        for how, cmd in (("threaded", [rnsim]), ("mpirun", mpi)):
            path = os.path.join(tmp, f"kept_{how}.h5")
            r = run(cmd + ["sweep", small, "--out", path, "--keep-trajectories"] + (["--threads", "2"] if how == "threaded" else []))
            if check(r.returncode == 0, f"--keep-trajectories, {how}: exit {r.returncode}: {r.stderr}"):
                kept[how] = path
                check(not os.path.exists(path + ".trajectories"), f"--keep-trajectories, {how}: the folder is left")
        if len(kept) == 2:
            with h5py.File(kept["threaded"], "r") as a, h5py.File(kept["mpirun"], "r") as b:
                check(sorted(a["trajectories"]) == sorted(b["trajectories"]) and len(a["trajectories"]) == 32,
                      f"--keep-trajectories: groups {sorted(b['trajectories'])}")
                check(int(np.sum(b["cases"]["worker"][()] >= WORKER_STRIDE)) > 0, "--keep-trajectories: rank 1 ran no case")
                for k in a["trajectories"]:
                    for name in ("trajectory/time", "trajectory/joint_position", "trajectory/base_orientation",
                                 "segments/end_goal_error"):
                        da, db = a["trajectories"][k].get(name), b["trajectories"][k].get(name)
                        check(da is not None and db is not None and same_bits(da[()], db[()]),
                              f"--keep-trajectories: /trajectories/{k}/{name} differs")

        # ---- killed with SIGKILL (a worker rank, then the writer), resumed ----
        for victim in (1, 0):
            res = os.path.join(tmp, f"resume{victim}.h5")
            cmd = mpi + ["sweep", sweep, "--out", res, "--snapshot-seconds", "0.1"]
            for _ in range(5):
                if killed_run(cmd, res, victim, want):
                    break
                for f in (res, res + ".journal"):  # it finished first: again
                    if os.path.exists(f):
                        os.remove(f)
            else:
                check(False, f"rank {victim}: five runs ended before they could be killed")
                continue
            r = run(cmd)
            if not check(r.returncode == 0, f"resume after rank {victim}: exit {r.returncode}: {r.stderr}"):
                continue
            s = summary(f"resume after rank {victim}", r)
            print(f"resumed: {s.get('cases_from_journal')} cases from the journal")
            check(s.get("ranks") == 2 and 0 < s.get("cases_from_journal", 0) < 200,
                  f"resume after rank {victim}: summary {s}")
            check(not os.path.exists(res + ".journal"), f"resume after rank {victim}: the journal is left")
            t, attrs, _ = read(res)
            check(bool(attrs["complete"]), f"resume after rank {victim}: not complete")
            compare_tables(f"resume after rank {victim}", t, want)

        # ---- bad input under mpirun: what the threaded run says and writes ----
        with open(sweep) as f:
            text = f.read()
        text = (text.replace("../../models/", os.path.join(src, "models") + "/")
                .replace("  max_segments: [1, 20]", "  max_segments: [1, 20]\n  tf: [10, -1]"))
        said = {}
        folder = os.path.join(tmp, "bad")  # the same for both runs: the line names the file
        for how, cmd in (("threaded", [rnsim]), ("mpirun", mpi)):
            shutil.rmtree(folder, ignore_errors=True)
            os.mkdir(folder)
            with open(os.path.join(folder, "bad.yaml"), "w") as f:
                f.write(text)
            r = run(cmd + ["sweep", os.path.join(folder, "bad.yaml"), "--out", os.path.join(folder, "bad.h5")])
            said[how] = (r.returncode, r.stdout, rnsim_lines(r.stderr),
                         sorted(os.listdir(folder)))
        check(said["threaded"][0] == 2 and len(said["threaded"][2]) == 1 and said["threaded"][1] == "",
              f"bad case, threaded: {said['threaded']}")
        check(said["mpirun"] == said["threaded"], f"bad case under mpirun: {said['mpirun']}, threaded {said['threaded']}")
        # ---- ranks that read other files (mpirun's MPMD form: rank 0's command : rank 1's) ----
        with open(os.path.join(folder, "other.yaml"), "w") as f:  # other samples, as many cases
            f.write(text.replace("\n  tf: [10, -1]", "").replace("seed: 7", "seed: 8"))
        with open(os.path.join(folder, "good.yaml"), "w") as f:
            f.write(text.replace("\n  tf: [10, -1]", ""))
        two = mpi[:mpi.index("-np")]
        for rank1, want_line in (("other.yaml", "rnsim: error: rank 1: its sweep is not rank 0's"),
                                 ("bad.yaml", "rnsim: error: rank 1: " + os.path.join(folder, "bad.yaml") + ": case 100: vary.tf")):
            for f in os.listdir(folder):
                if f.startswith("o.h5"):
                    os.remove(os.path.join(folder, f))
            for dry in ([], ["--dry-run"]):
                r = run(two + ["-np", "1", rnsim, "sweep", os.path.join(folder, "good.yaml"), "--out", os.path.join(folder, "o.h5")] + dry
                        + [":", "-np", "1", rnsim, "sweep", os.path.join(folder, rank1), "--out", os.path.join(folder, "o.h5")] + dry)
                lines = rnsim_lines(r.stderr)
                check(r.returncode == 2 and len(lines) == 1 and lines[0].startswith(want_line) and r.stdout == "",
                      f"rank 1 reads {rank1}{' (dry run)' if dry else ''}: exit {r.returncode}, stderr {r.stderr!r}, stdout {r.stdout[:200]!r}")
        r = run(mpi + ["inspect", "--model", os.path.join(src, "models", "paper_dual6dof.urdf")])
        lines = rnsim_lines(r.stderr)
        check(r.returncode == 2 and len(lines) == 1 and "only `rnsim sweep`" in lines[0] and r.stdout == "",
              f"inspect under mpirun -np 2: exit {r.returncode}, stderr {r.stderr!r}, stdout {r.stdout[:200]!r}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
    print(f"sweep_mpi: {len(failures)} failed checks")
    sys.exit(1 if failures else 0)
