"""Profiles from Python against exact results: the dilute exact solution (docs/physics/model.md
§4.4, its table and its Bessel-function form computed here independently) and the isothermal
atmosphere of an elastic bed (§4.3); the API around them."""

import math
import pickle

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO


def bessel_i(nu, x):
    """I_ν(x) by its power series Σ (x/2)^{2k+ν} / (k! Γ(k+ν+1)) (Abramowitz & Stegun 9.6.10)."""
    total, k = 0.0, 0
    while True:
        term = (x / 2) ** (2 * k + nu) / (math.factorial(k) * math.gamma(k + nu + 1))
        total += term
        if k > 5 and abs(term) < 1e-18 * abs(total):
            return total
        k += 1


# ε, T(0) at (n_A, q0) = (2.56, 3.3): docs/physics/model.md §4.4
DILUTE_TABLE = [(0.95, 12.1143238), (0.87, 2.8812470), (0.70, 1.0566432), (0.50, 0.6722951)]


@pytest.mark.parametrize("e,t0", DILUTE_TABLE)
def test_dilute_exact_solution(e, t0):
    c = gh.Closure("brey-dufty-kim-santos", restitution=e)
    # the dilute constants from the closure itself: κ = k √T, n μ = m T^{3/2}, P_c = Z n² T^{3/2}
    tiny = 1e-8
    co = c.evaluate([0.0, tiny], 1.0)
    k, m, Z = float(co.kappa[0]), float(co.n_mu[0]), float(co.pc[1]) / tiny**2
    nu, b = -m / (4 * (k - m)), math.sqrt(Z / (2 * (k - m)))
    n_a, q0 = 2.56, 3.3
    x_a = b * n_a
    t0_exact = q0**2 * bessel_i(nu, x_a) ** 2 / (4 * (k - m) ** 2 * x_a**2 * bessel_i(nu + 1, x_a) ** 2)
    assert abs(t0_exact / t0 - 1) < 5e-8
    p = gh.solve(c, area_density=n_a, heat_input=q0, tolerance=1e-10)
    assert abs(p.summary["bottom_temperature"] / t0_exact - 1) < 1e-8
    assert p.T[0] == p.summary["bottom_temperature"]
    # √T(s) = C s^ν I_ν(b s), C from T(0) at s = n_A
    C = math.sqrt(t0_exact) / (n_a**nu * bessel_i(nu, x_a))
    heights = np.linspace(0.0, p.height_of_mass_fraction(0.99), 40)
    at = p.at(heights)
    exact = np.array([(C * s**nu * bessel_i(nu, b * s)) ** 2 for s in at["column_mass"]])
    assert np.max(np.abs(at["T"] / exact - 1)) < 1e-8
    assert np.allclose(at["p"], at["column_mass"], rtol=0, atol=0)


def g_cs(phi):
    """G(φ) = ln φ + 2/(1-φ)³ + 1/(1-φ)² (docs/physics/model.md §4.3)."""
    return np.log(phi) + 2 / (1 - phi) ** 3 + 1 / (1 - phi) ** 2


@pytest.mark.parametrize("n_a,t", [(3.42, 2.0), (0.5, 10.0)])
def test_isothermal_atmosphere(n_a, t):
    p = gh.solve(closure="elastic-enskog", area_density=n_a, temperature=t, tolerance=1e-12)
    # n0 f(n0) = n_A / T with Carnahan–Starling f, by bisection
    def nf(n):
        phi = math.pi / 6 * n
        return n * (1 + phi + phi**2 - phi**3) / (1 - phi) ** 3
    lo, hi = 0.0, 6 / math.pi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if nf(mid) < n_a / t else (lo, mid)
    assert abs(p.n[0] / lo - 1) < 1e-12
    z_exact = t * (g_cs(math.pi / 6 * lo) - g_cs(math.pi / 6 * p.n))
    assert np.max(np.abs(p.z - z_exact) / np.maximum(z_exact, 1)) < 1e-10
    assert np.all(p.T == pytest.approx(t, rel=1e-14))
    assert np.all(p.q == 0.0)
    assert p.summary["temperature_min"] is None


def test_profile_api(tmp_path):
    scene = gh.Scene(REPO / "examples" / "n60g15.toml")
    assert scene.name == "N60 G15" and scene.area_density == 3.42
    p = gh.solve(scene)
    same = gh.solve(str(REPO / "examples" / "n60g15.toml"))
    assert np.array_equal(p.n, same.n)
    by_keys = gh.solve(gh.Closure("garzo-dufty", restitution=0.87), area_density=3.42,
                       heat_input=3.4)
    assert np.array_equal(by_keys.n, p.n)
    as_dict = gh.solve(scene.to_dict())
    assert np.array_equal(as_dict.T, p.T)
    # keywords override the scene's fields
    hotter = gh.solve(scene, heat_input=5.0)
    assert hotter.heat_input == 5.0 and hotter.summary["bottom_temperature"] > p.T[0]
    assert len(p) == len(p.z) == len(p.n) == len(p.column_mass)
    assert p.z[0] == 0.0 and np.all(np.diff(p.z) > 0)
    s = p.summary
    for key in ("bottom_density", "peak_density", "peak_height", "temperature_min",
                "center_of_mass", "mass_residual", "energy_residual", "validity", "warnings",
                "stats"):
        assert key in s
    assert s["stats"] == p.stats and p.stats["mesh_points"] == len(p)
    assert s["bottom_density"] == p.n[0]
    assert s["mass_residual"] < 1e-6
    # at(): array in, array out, any shape; the mesh points reproduce the mesh
    grid = np.array([[0.0, 1.0], [2.0, 3.0]])
    at = p.at(grid)
    assert at["n"].shape == (2, 2) and at["z"].tolist() == grid.tolist()
    mesh_at = p.at(p.z)
    assert np.allclose(mesh_at["n"], p.n, rtol=1e-12)
    with pytest.raises(gh.InputError):
        p.at([1.0, 1e9])
    # pickling keeps every number
    back = pickle.loads(pickle.dumps(p))
    assert np.array_equal(back.n, p.n) and back.summary == p.summary
    assert np.array_equal(back.at(grid)["T"], at["T"])
    sback = pickle.loads(pickle.dumps(scene))
    assert sback.to_json() == scene.to_json()
    # a JSON scene file is read as JSON
    f = tmp_path / "bed.json"
    f.write_text(scene.to_json())
    assert np.array_equal(gh.solve(f).n, p.n)
