"""Energy sinks from Python (docs/physics/sinks.md): the side wall of a tube in a scene, as a
keyword or a scene key, its elastic limit, and a twin experiment fitted with it."""

import numpy as np
import pytest

import granhydro as gh

TUBE = [{"type": "side-wall", "diameter": 4.891, "restitution": 0.9}]  # 9 mm / 1.84 mm


def test_a_scene_carries_its_sinks():
    gd = gh.Closure("garzo-dufty", restitution=0.87)
    by_keyword = gh.Scene(closure=gd, area_density=3.42, heat_input=3.4, sinks=TUBE)
    as_dict = gh.Scene({"closure": {"type": "garzo-dufty", "restitution": 0.87},
                        "area_density": 3.42, "heat_input": 3.4, "sinks": TUBE})
    assert by_keyword.title.endswith("sinks: side wall (D = 4.891 d, ε_sw = 0.9)")
    a, b = by_keyword.solve(), as_dict.solve()
    assert np.array_equal(a.n, b.n) and np.array_equal(a.T, b.T)
    # the wall takes energy: the same q0 keeps a colder, denser bed
    plain = gh.solve(gd, area_density=3.42, heat_input=3.4)
    assert a.summary["energy_residual"] < 1e-7
    assert a.T[0] < plain.T[0] and a.n[0] > plain.n[0]
    # an elastic wall is no sink, bit for bit
    elastic = [dict(TUBE[0], restitution=1.0)]
    same = gh.solve(gd, area_density=3.42, heat_input=3.4, sinks=elastic)
    assert np.array_equal(same.n, plain.n) and np.array_equal(same.T, plain.T)
    # and the scene round-trips with its sinks
    assert gh.Scene(by_keyword.to_dict()).title == by_keyword.title


def test_bad_sinks_are_input_errors():
    gd = gh.Closure("garzo-dufty", restitution=0.87)
    for bad in ([{"type": "side-wall", "diameter": 0.5, "restitution": 0.9}],
                [{"type": "lid"}], "side-wall"):
        with pytest.raises(gh.InputError):
            gh.solve(gd, area_density=3.42, heat_input=3.4, sinks=bad)


def test_a_twin_experiment_with_the_wall_recovers_the_truth():
    truth = gh.Closure("garzo-dufty", restitution=0.87)
    profile = gh.solve(truth, area_density=3.42, heat_input=3.4, sinks=TUBE)
    data = gh.synth(profile, heights=0.7 + 0.27 * np.arange(30), noise=0.03, seed=2, floor=0.6)
    ds = gh.Dataset("N60 G15", z=data["z"], n=data["n"], T=data["T"], n_err=data["n_err"],
                    T_err=data["T_err"], area_density=3.42, heat_input=3.0, floor=0.5)
    r = gh.fit(datasets=[ds], closure=truth.with_restitution(0.8), sinks=TUBE)
    assert r.converged
    assert abs(r.parameters["restitution"] - 0.87) < 3 * r.stderr["restitution"]


def test_q0_from_the_drive_with_a_floor_condition():
    # the study's N60 Γ15 floor: V = Γ g/ω = 15/ω*, ω* = 2π 50 Hz (1.84 mm/g)^{1/2}
    omega = 2 * np.pi * 50 * np.sqrt(1.84e-3 / 9.81)
    floor = {"type": "sine-floor", "velocity_amplitude": 15 / omega, "restitution": 0.9}
    gd = gh.Closure("garzo-dufty", restitution=0.87)
    p = gh.solve_floor(gd, area_density=3.42, floor=floor)
    walled = gh.solve_floor(gd, area_density=3.42, floor=floor, sinks=TUBE)
    small = gh.solve_floor(gd, area_density=3.42, floor=dict(floor, type="small-amplitude-floor"))
    # predicted, not given: the wall's loss is made up by a larger input from a colder floor
    assert 1.0 < p.heat_input < 100.0 and walled.heat_input > p.heat_input
    assert small.heat_input < p.heat_input
    # and the profile is the ordinary solve at that heat input
    same = gh.solve(gd, area_density=3.42, heat_input=p.heat_input, tolerance=1e-10)
    assert np.allclose(same.T, p.T, rtol=1e-12)
    with pytest.raises(gh.InputError):
        gh.solve_floor(gd, area_density=3.42, floor=dict(floor, restitution=2.0))


def test_a_scene_dict_may_name_its_floor():
    floor = {"type": "sine-floor", "velocity_amplitude": 3.4862, "restitution": 0.9}
    scene = gh.Scene({"closure": {"type": "garzo-dufty", "restitution": 0.87},
                      "area_density": 3.42, "floor": floor, "sinks": TUBE})
    assert "q0* from the sine floor (V = 3.4862, ε_w = 0.9)" in scene.title
    p = scene.solve()
    same = gh.solve_floor(gh.Closure("garzo-dufty", restitution=0.87), area_density=3.42,
                          floor=floor, sinks=TUBE, tolerance=1e-8)
    assert p.heat_input == same.heat_input


def test_the_package_has_the_workspace_version():
    # issue 31, item 17: `granhydro.__version__` is Cargo.toml's version
    import re

    from conftest import REPO

    cargo = (REPO / "Cargo.toml").read_text(encoding="utf-8")
    version = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    assert gh.__version__ == version
