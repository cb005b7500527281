#!/usr/bin/python3
"""The Python binding's cost against the same work in C++ (docs/python.md, bench/README.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--rounds 15] [--batch 48]

1. model.inspect(q) per call from Python against inspectModel in a C++ loop (rnsim._rnsim's
   _bench_inspect, the same process): the binding's overhead per call (goal <= 2 us); then of
   it, the result built and dropped alone (_bench_inspect_result) and inspectModel called once
   per Python call.
2. A one-segment plan, rnsim.plan from Python against the C++ caller's steps (option table,
   validate, resolvedFor, runPlan: _bench_plan): the ratio (goal within 5 %), of the medians and
   the median of the rounds' ratios; then the C++ steps called once per Python call, which
   splits the difference into the binding's own steps and what Python between plans costs them.
3. A batch of plans (--batch, 48) in a ThreadPoolExecutor of 2 against the serial loop, on
   cores 0 and 1 (goal >= 1.8x), and the same plans on 1 and 2 C++ threads (_bench_plans),
   with each plan's CPU time in the pair over alone and the cores kept busy.
Each round runs the Python and C++ measurements back to back (interleaved); medians over rounds
are printed. Parts 1 and 2 time the thread's CPU time (time.thread_time, CLOCK_THREAD_CPUTIME_ID
in C++), so that time spent descheduled while other processes run does not count; part 3 is wall
time (its two ratios are CPU times). Parts 1 and 2 run on core 1 only (sched_setaffinity), part 3 on cores 0 and 1.
"""
import argparse
import os
import statistics
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import rnsim
from rnsim import _rnsim

HERE = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--rounds", type=int, default=15, help="rounds (inspect: 4x as many blocks; plan: 6x; threads: half)")
parser.add_argument("--batch", type=int, default=48, help="plans in the thread-pool batch (part 3)")
parser.add_argument("--parts", default="1,2,3", help="which parts to run, e.g. 2 or 1,3")
parser.add_argument("--model", default=os.path.join(HERE, "..", "models", "paper_dual6dof.urdf"))
args = parser.parse_args()
parts = {int(p) for p in args.parts.split(",")}

model = rnsim.Model.from_urdf(args.model)
n = len(model.joint_names)
rng = np.random.default_rng(3)
q = rng.uniform(-0.5, 0.5, n)
q0 = np.zeros(n)
qf = rng.uniform(-0.5, 0.5, n)
PLAN = dict(tf=5, max_segments=1)
med = statistics.median

cores = sorted(os.sched_getaffinity(0))
single = {1} if 1 in cores else {cores[0]}
os.sched_setaffinity(0, single)

if 1 in parts:
    # ---- 1. inspect: blocks of K calls, each side timed as a whole block (mean per call), the
    # Python and C++ blocks alternating; the median over many short blocks drops the blocks another
    # process interrupted ----
    K = 200
    TOP = ("q", "total_mass", "center_of_mass", "H_b", "H_bm", "H_m", "Ht_b", "Ht_bm")
    ARM = ("name", "joints", "end_effectors", "Ht_bm", "Ht_bm_singular_values", "rns_block")
    EE = ("name", "position", "quaternion", "jacobian", "generalized_jacobian")

    def read_items(m):
        """Every quantity of the result by key, as from the dict of `rnsim inspect --json`."""
        for k in TOP:
            m[k]
        for a in m["arms"]:
            for k in ARM:
                a[k]
        for e in m["end_effectors"]:
            for k in EE:
                e[k]

    def read_attributes(m):
        """Every quantity of the result as an attribute (m.H_b)."""
        m.q, m.total_mass, m.center_of_mass, m.H_b, m.H_bm, m.H_m, m.Ht_b, m.Ht_bm
        for a in m.arms:
            a.name, a.joints, a.end_effectors, a.Ht_bm, a.Ht_bm_singular_values, a.rns_block
        for e in m.end_effectors:
            e.name, e.position, e.quaternion, e.jacobian, e.generalized_jacobian

    has_attributes = hasattr(model.inspect(q), "H_b")
    py_inspect, cpp_inspect, py_items, py_attrs = [], [], [], []
    model.inspect(q), _rnsim._bench_inspect(model, q, 100)  # warm up
    for _ in range(args.rounds * 4):
        t0 = time.thread_time()
        for _ in range(K):
            model.inspect(q)
        py_inspect.append((time.thread_time() - t0) / K)
        cpp_inspect.append(_rnsim._bench_inspect(model, q, K))
        t0 = time.thread_time()
        for _ in range(K):
            read_items(model.inspect(q))
        py_items.append((time.thread_time() - t0) / K)
        if has_attributes:
            t0 = time.thread_time()
            for _ in range(K):
                read_attributes(model.inspect(q))
            py_attrs.append((time.thread_time() - t0) / K)
    # the Python loop's own cost (a call of a trivial bound method), for reference
    t0 = time.thread_time()
    for _ in range(K * 10):
        model.total_mass
    loop = (time.thread_time() - t0) / (K * 10)
    # where the overhead goes: (a) the binding's own part, the result dict built from one
    # InspectData and dropped, in C++; (b) inspectModel called once per Python call instead of in a
    # C++ loop: _bench_inspect(q, 1) per call minus _bench_inspect(q, 0) per call (the call, its
    # GIL release and clock reads without the work), against the C++ block's per-call time
    build, once, empty = [], [], []
    for _ in range(args.rounds * 2):
        build.append(_rnsim._bench_inspect_result(model, q, K))
        t0 = time.thread_time()
        for _ in range(K):
            _rnsim._bench_inspect(model, q, 1)
        once.append((time.thread_time() - t0) / K)
        t0 = time.thread_time()
        for _ in range(K):
            _rnsim._bench_inspect(model, q, 0)
        empty.append((time.thread_time() - t0) / K)
    p_i, c_i = med(py_inspect), med(cpp_inspect)
    print(f"inspect (paper model, {n} joints), CPU time: Python {p_i * 1e6:.2f} us, C++ {c_i * 1e6:.2f} us per call; "
          f"overhead {(p_i - c_i) * 1e6:.2f} us (goal <= 2 us), ratio {p_i / c_i:.3f}; "
          f"per-block overheads: quartiles {np.percentile(np.subtract(py_inspect, cpp_inspect), [25, 75]) * 1e6} us; "
          f"a bare property access {loop * 1e6:.2f} us")
    print(f"  of it: building and dropping the result {med(build) * 1e6:.2f} us; inspectModel once per Python "
          f"call {(med(once) - med(empty)) * 1e6:.2f} us against {c_i * 1e6:.2f} us in the C++ loop")
    print(f"  then reading every quantity of the result: by key (m['H_b'], the arms' and end effectors' too) "
          f"{(med(py_items) - p_i) * 1e6:.2f} us" +
          (f", as attributes (m.H_b) {(med(py_attrs) - p_i) * 1e6:.2f} us" if has_attributes else "") +
          f"; inspect and every quantity by key: overhead {(med(py_items) - c_i) * 1e6:.2f} us over the C++ call")

if 2 in parts:
    # ---- 2. one-segment plan ----
    R = 3
    py_plan, cpp_plan, cpp_once = [], [], []
    rnsim.plan(model, q0, qf, **PLAN), _rnsim._bench_plan(model, q0, qf, PLAN, 1)
    for _ in range(args.rounds * 6):
        t = []
        for _ in range(R):
            t0 = time.thread_time()
            rnsim.plan(model, q0, qf, **PLAN)
            t.append(time.thread_time() - t0)
        py_plan.append(med(t))
        cpp_plan.append(med(_rnsim._bench_plan(model, q0, qf, PLAN, R)))
        cpp_once.append(med([_rnsim._bench_plan(model, q0, qf, PLAN, 1)[0] for _ in range(R)]))
    p_p, c_p = med(py_plan), med(cpp_plan)
    per_round = np.divide(py_plan, cpp_plan)
    print(f"one-segment plan (tf 5, sample_dt 0.05), CPU time: Python {p_p * 1e3:.3f} ms, C++ {c_p * 1e3:.3f} ms; "
          f"ratio {p_p / c_p:.4f} (goal <= 1.05); per round ({len(per_round)} rounds of {R} + {R} calls): median "
          f"{med(per_round):.4f}, quartiles {np.percentile(per_round, 25):.4f} {np.percentile(per_round, 75):.4f}")
    print(f"  of it: the C++ steps called once per Python call (_bench_plan(..., 1): Python runs between the plans, "
          f"as between rnsim.plan calls) {med(cpp_once) * 1e3:.3f} ms, ratio {med(cpp_once) / c_p:.4f} to the C++ loop; "
          f"the binding's own steps {(p_p - med(cpp_once)) * 1e6:.1f} us a call")

if 3 in parts:
    # ---- 3. thread pool on 2 cores, against the machine's own ceiling: the same plans on two C++
    # threads that never touch Python (_bench_plans: the calling thread and one started thread, each
    # taking the next plan, GIL released throughout). A batch of --batch plans (48: about 90 ms on
    # one idle core), so that the threads' start and the batch's last plan (one thread idle while
    # the other finishes it) are a few per cent of it, not a third as with 8 plans. Besides the wall
    # times: each plan's CPU time in the pair over its CPU time alone (above 1: the two threads slow
    # each other, in the library or in the machine), and the cores kept busy (below 2: the threads
    # did not get two cores, e.g. other processes ran) ----
    two = set(cores[:2])
    os.sched_setaffinity(0, two)
    goals = [rng.uniform(-0.5, 0.5, n) for _ in range(args.batch)]

    def run(g):
        t0 = time.thread_time()
        rnsim.plan(model, q0, g, **PLAN)
        return time.thread_time() - t0

    serial_t, pool_t, busy, cpu_ratio = [], [], [], []
    cpp1_t, cpp2_t, cpp_busy, cpp_ratio = [], [], [], []
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(run, goals[:4]))
        for _ in range(max(3, args.rounds // 2)):
            t0 = time.perf_counter()
            alone = [run(g) for g in goals]
            serial_t.append(time.perf_counter() - t0)
            t0, c0 = time.perf_counter(), time.process_time()
            pair = list(pool.map(run, goals))
            pool_t.append(time.perf_counter() - t0)
            busy.append((time.process_time() - c0) / pool_t[-1])
            cpu_ratio.append(sum(pair) / sum(alone))
            w1, c1 = _rnsim._bench_plans(model, q0, goals, PLAN, 1)
            w2, c2 = _rnsim._bench_plans(model, q0, goals, PLAN, 2)
            cpp1_t.append(w1)
            cpp2_t.append(w2)
            cpp_busy.append(sum(c2) / w2)
            cpp_ratio.append(sum(c2) / sum(c1))
    s_t, p_t = med(serial_t), med(pool_t)
    ceiling = med(cpp1_t) / med(cpp2_t)
    print(f"{len(goals)} one-segment plans on cores {sorted(two)}: serial {s_t * 1e3:.1f} ms, ThreadPoolExecutor(2) "
          f"{p_t * 1e3:.1f} ms; speed-up {s_t / p_t:.2f}x (goal >= 1.8x), cores busy {med(busy):.2f}, "
          f"CPU per plan in the pool / alone {med(cpu_ratio):.3f}")
    print(f"the same plans on 2 C++ threads without Python: 1 thread {med(cpp1_t) * 1e3:.1f} ms, 2 threads "
          f"{med(cpp2_t) * 1e3:.1f} ms; speed-up {ceiling:.2f}x (what the machine gives), cores busy "
          f"{med(cpp_busy):.2f}, CPU per plan in the pair / alone {med(cpp_ratio):.3f}; "
          f"Python's speed-up / C++'s {s_t / p_t / ceiling:.2f}")
print(f"load average while measuring: {os.getloadavg()[0]:.2f} (other processes share the cores)")
