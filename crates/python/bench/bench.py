"""Benchmarks of the Python package against its Rust core (medians; not run in CI):

1. the Python overhead of `granhydro.solve` per profile: the wall time of the call minus the
   Rust solve inside it (timed in Rust, `Profile.stats["seconds"]`), for the study's four
   Garzó–Dufty beds at tolerance 1e-8 (target: at most 10 % of the Rust time);
2. `Closure.evaluate` on 10⁶ states against the Rust loop it runs (timed in Rust on the same
   arrays, `granhydro._granhydro._evaluate_seconds`) (target: at least 70 % of the Rust
   throughput);
3. for reference, a hand-written scipy solve of the N60 G15 bed: shooting upward in z with
   `scipy.integrate.solve_ivp` on dp/dz = -n, dq/dz = -P_c, q = -κ dT/dz - μ dn/dz,
   p = n T f(n) from p(0) = n_A, q(0) = q0, bisecting on n*(0) (docs/physics/model.md §5), the
   coefficients from granhydro's closure (so the scipy time is a lower bound of a fully
   hand-written one).

    python crates/python/bench/bench.py [--quick]

Needs granhydro, numpy and (for 3.) scipy.
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np

import granhydro as gh
from granhydro import _granhydro

REPO = Path(__file__).resolve().parents[3]
QUICK = "--quick" in sys.argv


def solve_overhead(repeats):
    """Per bed: medians of the Rust solve, of the overhead of `solve(scene)` and of
    `solve(closure, area_density=..., heat_input=...)` around it, and of reading the six
    mesh arrays of the profile."""
    rows = []
    for bed in ("n45g15", "n60g15", "n80g15", "n60g18"):
        scene = gh.Scene(REPO / "examples" / f"{bed}.toml")
        closure, area = scene.closure, scene.area_density
        heat = scene.to_dict()["heat_input"]
        for _ in range(20):
            gh.solve(scene)
        rusts, over_scene, over_keys, arrays = [], [], [], []
        for _ in range(repeats):
            start = time.perf_counter()
            p = gh.solve(scene)
            over_scene.append(time.perf_counter() - start - p.stats["seconds"])
            rusts.append(p.stats["seconds"])
            start = time.perf_counter()
            p = gh.solve(closure, area_density=area, heat_input=heat)
            over_keys.append(time.perf_counter() - start - p.stats["seconds"])
            start = time.perf_counter()
            _ = (p.z, p.n, p.T, p.p, p.q, p.column_mass)
            arrays.append(time.perf_counter() - start)
        rows.append((bed, *(statistics.median(x) for x in (rusts, over_scene, over_keys, arrays))))
    return rows


def evaluate_throughput(count, repeats):
    rng = np.random.default_rng(7)
    n = rng.uniform(0.01, 0.9, count)
    T = rng.uniform(0.1, 10.0, count)
    c = gh.Closure("garzo-dufty", restitution=0.87)
    c.evaluate(n[:1000], T[:1000])
    py, rust = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        c.evaluate(n, T)
        py.append(time.perf_counter() - start)
        rust.append(_granhydro._evaluate_seconds(c, n, T))
    return statistics.median(rust), statistics.median(py)


class _Packed(Exception):
    """A shot that reached the packing density (or left the fluid states)."""


def scipy_solve(z_max=40.0, rtol=1e-8, bisections=45):
    """The N60 G15 bed by shooting upward in z, as such solves are written by hand: for a
    floor density n0 (T0 from n0 T0 f(n0) = n_A) integrate (n, T, q) up from q(0) = q0 with
    `solve_ivp` (LSODA) and bisect on n0: a shot whose heat runs out (q = 0) had n0 too low,
    any other (it packs, or still carries heat at z_max) too high (docs/physics/model.md §5)."""
    from scipy.integrate import solve_ivp

    c = gh.Closure("garzo-dufty", restitution=0.87)
    n_a, q0 = 3.42, 3.4
    cap = 0.99 * c.packing_density

    def rhs(z, y):
        n, T, q = y
        if not (0.0 < n < cap and T > 0.0):
            raise _Packed
        co = c.evaluate(n, T)
        f, dfdn, pc, kappa, mu = (float(x) for x in (co.f, co.dfdn, co.pc, co.kappa, co.mu))
        a = (f + n * dfdn) * T
        b = n * f
        det = -a * kappa + b * mu
        return [(n * kappa - b * q) / det, (a * q - mu * n) / det, -pc]

    def out_of_heat(z, y):
        return y[2]
    out_of_heat.terminal = True

    def runs_out_of_heat(n0):
        T0 = n_a / (n0 * float(c.evaluate(n0, 1.0).f))
        try:
            sol = solve_ivp(rhs, (0.0, z_max), [n0, T0, q0], method="LSODA", rtol=rtol,
                            atol=1e-12, events=[out_of_heat])
        except _Packed:
            return False
        return sol.t_events[0].size > 0

    lo, hi = 1e-3, 0.999 * cap
    start = time.perf_counter()
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        if runs_out_of_heat(mid):
            lo = mid
        else:
            hi = mid
    seconds = time.perf_counter() - start
    n0 = 0.5 * (lo + hi)
    return seconds, n0, n_a / (n0 * float(c.evaluate(n0, 1.0).f))


def main():
    repeats = 50 if QUICK else 300
    print(f"1. granhydro.solve: Python overhead per profile (median of {repeats})")
    print(f"{'bed':<8} {'Rust solve ms':>14} {'solve(scene) µs':>16} {'%':>6} "
          f"{'solve(closure, ...) µs':>23} {'%':>6} {'six arrays µs':>14}")
    for bed, rust, scene, keys, arrays in solve_overhead(repeats):
        print(f"{bed:<8} {rust * 1e3:14.3f} {scene * 1e6:16.1f} {100 * scene / rust:5.1f}% "
              f"{keys * 1e6:23.1f} {100 * keys / rust:5.1f}% {arrays * 1e6:14.1f}")
    count = 10**6
    rust, py = evaluate_throughput(count, 5 if QUICK else 11)
    print(f"\n2. Closure.evaluate on {count:.0e} states (Garzó–Dufty; median)")
    print(f"{'':<22} {'s':>8} {'states/s':>12}")
    print(f"{'Rust loop':<22} {rust:8.4f} {count / rust:12.3e}")
    print(f"{'Closure.evaluate':<22} {py:8.4f} {count / py:12.3e}")
    print(f"Python throughput = {100 * rust / py:.1f} % of Rust")
    try:
        runs = [scipy_solve() for _ in range(1 if QUICK else 3)]
        seconds = statistics.median(r[0] for r in runs)
        n0, T0 = runs[0][1], runs[0][2]
    except ImportError:
        print("\n3. scipy not installed: no reference solve")
        return
    p = gh.solve(REPO / "examples" / "n60g15.toml")
    print("\n3. The N60 G15 bed by hand: scipy solve_ivp (LSODA, rtol 1e-8) shooting upward, "
          "45 bisections on n*(0)")
    print(f"scipy: {seconds:.3f} s (median of {len(runs)}), n*(0) = {n0:.9f}, T*(0) = {T0:.9f}")
    print(f"granhydro: {p.stats['seconds'] * 1e3:.3f} ms, n*(0) = {p.n[0]:.9f}, T*(0) = {p.T[0]:.9f} "
          f"(the scipy solve takes {seconds / p.stats['seconds']:.0f} times as long)")


if __name__ == "__main__":
    main()
