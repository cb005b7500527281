"""plan and simulate release the GIL: a ThreadPoolExecutor of 2 over plans gives the results of
the serial loop, bit for bit. The speed-up is printed (measured in bench/bench_python.py), not
asserted."""
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import rnsim
from test_plan import Q0, QF


def goals(k):
    rng = np.random.default_rng(11)
    return [QF + rng.uniform(-0.2, 0.2, size=QF.size) for _ in range(k)]


def key(p):
    s = dict(p.summary)
    s.pop("wall_seconds")
    return s, p.state


def test_thread_pool_of_plans_equals_serial(paper):
    qfs = goals(6)
    run = lambda qf: rnsim.plan(paper, Q0, qf, tf=4, max_segments=2)
    t0 = time.perf_counter()
    serial = [run(qf) for qf in qfs]
    t1 = time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, qfs))
    t2 = time.perf_counter()
    for a, b in zip(serial, threaded, strict=True):
        (sa, xa), (sb, xb) = key(a), key(b)
        assert sa == sb
        assert np.array_equal(xa, xb)
    print(f"6 plans: serial {t1 - t0:.3f} s, 2 threads {t2 - t1:.3f} s, speed-up {(t1 - t0) / (t2 - t1):.2f}x")


def test_thread_pool_of_simulations_equals_serial(paper):
    plans = [rnsim.plan(paper, Q0, qf, tf=3, max_segments=1) for qf in goals(4)]
    run = lambda p: rnsim.simulate(p, kp=50, kd=10)
    serial = [run(p) for p in plans]
    with ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, plans))
    for a, b in zip(serial, threaded, strict=True):
        sa, sb = dict(a.summary), dict(b.summary)
        sa.pop("wall_seconds"), sb.pop("wall_seconds")
        assert sa == sb and np.array_equal(a.state, b.state)
