"""The GIL is released during solves and fits: two Python threads run side by side."""

import os
import threading
import time

import numpy as np
import pytest

import granhydro as gh

SCENES = [gh.Scene(closure=gh.Closure("garzo-dufty", restitution=0.87), area_density=a,
                   heat_input=q, tolerance=1e-10)
          for a in (2.0, 3.42, 4.56) for q in (2.0, 3.4, 5.0)]


def work(out, k):
    profiles = []
    for _ in range(12):
        profiles.extend(gh.solve(s) for s in SCENES)
    out[k] = profiles


def side_by_side(out):
    """Wall times of the work on one thread and on two threads at once."""
    start = time.perf_counter()
    work(out, "serial")
    one = time.perf_counter() - start
    threads = [threading.Thread(target=work, args=(out, k)) for k in ("a", "b")]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return one, time.perf_counter() - start


def rust_speedup():
    """The speedup of two Rust threads over one on the same kind of work, no Python involved
    (a sweep of the same beds): what the machine's cores give right now."""
    sweep = gh.Sweep(scene=SCENES[4], axes={"heat_input": np.geomspace(1.0, 20.0, 120)})
    start = time.perf_counter()
    sweep.run(threads=1)
    one = time.perf_counter() - start
    start = time.perf_counter()
    sweep.run(threads=2)
    return one / (time.perf_counter() - start)


def test_two_threads_take_well_under_twice_one():
    assert len(os.sched_getaffinity(0)) >= 2, "needs two cores"
    out = {}
    work(out, "warm")
    # The machine's two cores may be shared with other work: the best of three tries, each
    # beside a control (two Rust threads against one).
    tries = []
    for _ in range(3):
        one, two = side_by_side(out)
        control = rust_speedup()
        tries.append((two / one, control))
        print(f"one thread {one:.3f} s, two threads side by side {two:.3f} s ({two / one:.2f} x); "
              f"two Rust threads run {control:.2f} times as fast as one")
        if two / one < 1.5:
            break
    # objects are shared safely: the same results from every thread
    for k in ("a", "b"):
        assert all(np.array_equal(p.n, q.n) for p, q in zip(out[k], out["serial"]))
    ratio, control = min(tries)
    if ratio >= 1.5 and max(c for _, c in tries) < 1.6:
        pytest.skip(f"the cores are busy: even two Rust threads ran only "
                    f"{max(c for _, c in tries):.2f} times as fast as one (two Python threads: "
                    f"{ratio:.2f} times the wall time of one)")
    assert ratio < 1.5, tries


def test_python_runs_while_a_solve_holds_no_gil():
    """While another thread solves, this one keeps running Python code: the GIL is free."""
    done = threading.Event()

    def solver():
        for _ in range(20):
            for s in SCENES:
                gh.solve(s)
        done.set()

    t = threading.Thread(target=solver)
    ticks = 0
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0)
    t.join()
    # with the GIL held through each solve (0.5 ms), the loop would get only a switch per solve
    assert ticks > 20 * len(SCENES), ticks
