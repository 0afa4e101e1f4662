"""The two-temperature model from Python (docs/physics/two-temperature.md): a scene names its
temperature model, solve_model solves it, and the products of one temperature say so."""

import pathlib

import numpy as np
import pytest

import granhydro as gh

EXAMPLES = pathlib.Path(__file__).resolve().parents[3] / "examples"
TUBE = [{"type": "side-wall", "diameter": 4.891, "restitution": 0.9}]


def scene(**extra):
    keys = {"closure": {"type": "garzo-dufty", "restitution": 0.87}, "area_density": 3.42,
            "heat_input": 3.4, "sinks": TUBE, "temperature_model": {"type": "two-temperature"}}
    keys.update(extra)
    return {k: v for k, v in keys.items() if v is not None}


def test_solve_model_gives_both_temperatures_and_the_floors_split():
    p = gh.solve_model(scene())
    assert isinstance(p, gh.TwoTemperatureProfile)
    assert p.heat_input == 3.4 and p.area_density == 3.42 and len(p) > 100
    assert p.z[0] == 0.0 and np.all(np.diff(p.z) > 0)
    # the floor feeds the vertical motion: q_z(0) = q0, q_x(0) = 0, T_z > T_x there
    assert p.q_z[0] == pytest.approx(3.4, rel=1e-9) and abs(p.q_x[0]) < 1e-9
    assert p.T_z[0] > 1.5 * p.T_x[0]
    np.testing.assert_allclose(p.T, (p.T_z + 2 * p.T_x) / 3, rtol=1e-12)
    n, t, t_z, t_x = p.at(2.0)
    assert t_z > t_x and n > 0 and t == pytest.approx((t_z + 2 * t_x) / 3, rel=1e-12)
    with pytest.raises(gh.InputError, match="give a height"):
        p.at(-1.0)


def test_a_scene_file_with_a_floor_predicts_its_heat_input():
    p = gh.solve_model(str(EXAMPLES / "n60g15-two.toml"))
    # the simulated bed takes q0* = 7.61 from its floor (examples/report/REPORT.md)
    assert 7.0 < p.heat_input < 9.0


def test_one_temperature_scenes_give_a_profile_and_one_temperature_products_refuse_two():
    one = gh.solve_model(scene(temperature_model={"type": "one-temperature"}))
    assert isinstance(one, gh.Profile)
    plain = gh.solve(gh.Scene(scene(temperature_model={"type": "one-temperature"})))
    assert np.array_equal(one.n, plain.n)
    with pytest.raises(gh.InputError, match="one-temperature model only"):
        gh.Scene(scene()).solve()


def test_bad_temperature_models_are_input_errors():
    with pytest.raises(gh.InputError, match="exchange_scale"):
        gh.solve_model(scene(temperature_model={"type": "two-temperature", "exchange_scale": 0}))
    with pytest.raises(gh.InputError, match="isotropic"):
        gh.solve_model(scene(heat_input=None, temperature=1.0,
                             closure={"type": "elastic-enskog"}, sinks=[]))


def test_a_two_temperature_fit_recovers_its_twin_and_its_profiles_pickle():
    import pickle
    truth = gh.solve_model(scene())
    heights = 0.5 + 0.27 * np.arange(30)
    # twin data from the two-temperature profile, floor at z0 = 0.4, 3 % noise
    rng = np.random.default_rng(3)
    z = heights
    n = np.array([truth.at(h - 0.4)[0] for h in z])
    t = np.array([truth.at(h - 0.4)[1] for h in z])
    data = gh.Dataset("N60", z=z, n=n * (1 + 0.03 * rng.standard_normal(z.size)),
                      T=t * (1 + 0.03 * rng.standard_normal(z.size)), n_err=0.03 * n,
                      T_err=0.03 * t, area_density=3.42, heat_input=3.0, floor=0.5)
    r = gh.fit(datasets=[data], closure=gh.Closure("garzo-dufty", restitution=0.8),
               sinks=TUBE, temperature_model={"type": "two-temperature"})
    assert abs(r.parameters["restitution"] - 0.87) < 3 * r.stderr["restitution"]
    (profile,) = r.profiles
    assert isinstance(profile, gh.TwoTemperatureProfile) and profile.seconds is None
    back = pickle.loads(pickle.dumps(profile))
    assert np.array_equal(back.T_z, profile.T_z) and back.at(1.3) == profile.at(1.3)
    again = pickle.loads(pickle.dumps(r))
    assert np.array_equal(again.profiles[0].T_x, profile.T_x)
    with pytest.raises(gh.InputError, match="temperature_model"):
        gh.fit(datasets=[data], closure=gh.Closure("garzo-dufty", restitution=0.8),
               temperature_model={"type": "two-temperature", "exchange_scale": -1})


def test_a_sweep_of_a_two_temperature_scene_has_its_columns():
    s = gh.Sweep(scene=gh.Scene(scene()), axes={"heat_input": [3.4, 7.6]})
    assert "bottom_vertical_temperature" in s.columns
    r = s.run()
    assert list(r["outcome"]) == ["profile", "profile"]
    direct = gh.solve_model(scene(heat_input=7.6))
    assert r["bottom_vertical_temperature"][1] == pytest.approx(direct.T_z[0], rel=1e-15)
    assert np.all(r["bottom_vertical_temperature"] > r["bottom_horizontal_temperature"])


def test_a_data_set_may_take_its_heat_input_from_the_drive():
    import pickle
    floor = {"type": "small-amplitude-floor", "velocity_amplitude": 3.4862, "restitution": 0.9}
    truth = gh.solve_model(scene(heat_input=None, floor=floor))
    z = 0.7 + 0.27 * np.arange(30)
    n = np.array([truth.at(h - 0.6)[0] for h in z])
    t = np.array([truth.at(h - 0.6)[1] for h in z])
    data = gh.Dataset("N60", z=z, n=n, T=t, n_err=0.03 * n, T_err=0.03 * t, area_density=3.42,
                      floor_condition=floor, floor=0.7)
    again = pickle.loads(pickle.dumps(data))
    assert np.array_equal(again.n, data.n)
    r = gh.fit(datasets=[again], closure=gh.Closure("garzo-dufty", restitution=0.8),
               sinks=TUBE, temperature_model={"type": "two-temperature"})
    assert set(r.parameters) == {"restitution", "N60/floor"}
    # exact data: the truth comes back
    assert r.parameters["restitution"] == pytest.approx(0.87, abs=1e-5)
    (d,) = r.datasets
    assert d["heat_input"] == pytest.approx(truth.heat_input, rel=1e-4)
    with pytest.raises(gh.InputError, match="not both"):
        gh.Dataset("N60", z=z, n=n, T=t, area_density=3.42, heat_input=3.0,
                   floor_condition=floor)
    with pytest.raises(gh.InputError, match="one of them"):
        gh.Dataset("N60", z=z, n=n, T=t, area_density=3.42)
