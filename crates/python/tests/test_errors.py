"""The error mapping: bad input is InputError (a ValueError), a numerical outcome SolveError
(a RuntimeError), each with its typed kind, its fields as attributes and the library's
message; exceptions pickle with them."""

import pickle

import pytest

import granhydro as gh


def test_classes():
    assert issubclass(gh.InputError, ValueError)
    assert issubclass(gh.SolveError, RuntimeError)


def test_reaches_packing_is_a_solve_error_with_its_fields():
    c = gh.Closure("garzo-dufty", restitution=0.87)
    with pytest.raises(gh.SolveError) as err:
        gh.solve(c, area_density=30.0, heat_input=0.1)
    e = err.value
    assert e.kind == "reaches_packing"
    assert e.model == "carnahan-starling" and e.area_density == 30.0
    assert 0 < e.column_mass < 30.0 and e.density <= e.limit
    assert e.fields["limit_phi"] == pytest.approx(0.64)
    assert str(e).startswith("the bed reaches close packing")
    back = pickle.loads(pickle.dumps(e))
    assert isinstance(back, gh.SolveError) and back.kind == e.kind
    assert back.density == e.density and str(back) == str(e)


def test_no_free_surface():
    with pytest.raises(gh.SolveError) as err:
        gh.solve(gh.Closure("garzo-dufty", restitution=0.3), area_density=1.0, heat_input=1.0)
    assert err.value.kind == "no_free_surface"
    assert err.value.closure == "garzo-dufty" and err.value.nu <= -1
    assert err.value.restitution == 0.3


def test_bad_input_is_an_input_error():
    c = gh.Closure("garzo-dufty", restitution=0.87)
    with pytest.raises(gh.InputError) as err:
        gh.solve(c, area_density=-1.0, heat_input=1.0)
    assert err.value.kind == "invalid_input" and err.value.value == -1.0
    with pytest.raises(gh.InputError) as err:
        gh.solve(c, area_density=1.0)
    assert err.value.kind == "drive" and err.value.found == "neither"
    with pytest.raises(gh.InputError) as err:
        gh.solve(closure="elastic-enskog", area_density=1.0, heat_input=1.0)
    assert err.value.kind == "no_dissipation"
    with pytest.raises(gh.InputError) as err:
        gh.Closure("garzo-dufty", restitution=1.5)
    assert "restitution" in str(err.value)
    with pytest.raises(gh.InputError, match="unknown closure `nope`"):
        gh.Closure("nope")
    with pytest.raises(gh.InputError) as err:
        c.with_parameter("colour", "red")
    assert err.value.kind == "unknown_parameter" and "restitution" in err.value.valid
    with pytest.raises(gh.InputError, match="radau5"):
        gh.solve(c, area_density=1.0, heat_input=1.0, method="euler")
    with pytest.raises(gh.InputError, match="cannot read scene file"):
        gh.solve("/nonexistent/scene.toml")
    with pytest.raises(gh.InputError):
        gh.solve({"closure": {"type": "lun", "restitution": 0.9}, "area_density": 1.0,
                  "heat_input": 1.0, "colour": 3})


def test_sweep_and_fit_setup_errors(tmp_path):
    scene = {"closure": {"type": "garzo-dufty", "restitution": 0.87}, "area_density": 3.42,
             "heat_input": 3.4}
    with pytest.raises(gh.InputError) as err:
        gh.Sweep(scene=scene, axes={"colour": [1.0]})
    assert err.value.kind == "unknown_axis" and "restitution" in err.value.valid
    with pytest.raises(gh.InputError) as err:
        gh.Sweep(scene=scene, axes={"heat_input": {"log": [-1.0, 10.0], "points": 3}})
    assert err.value.kind == "field"
    # issue 31, item 17: a negative bed or thread count is an InputError, not an OverflowError
    s = gh.Sweep(scene=scene, axes={"heat_input": [1.0, 2.0]})
    with pytest.raises(gh.InputError, match="bed -1 is not in the sweep"):
        s.run([-1])
    with pytest.raises(gh.InputError, match="threads must be"):
        s.run(threads=-2)
    # issue 31, item 13: a typo gets the nearest valid key
    with pytest.raises(gh.InputError, match="did you mean `area_density`"):
        gh.solve({"closure": {"type": "lun", "restitution": 0.9}, "area_densty": 1.0,
                  "heat_input": 1.0})
    with pytest.raises(gh.InputError):
        gh.Dataset("d", z=[1.0, 2.0], n=[0.1], T=[1.0, 1.0], area_density=1.0, heat_input=1.0)
    with pytest.raises(gh.InputError, match="error bar must be > 0"):
        gh.Dataset("d", z=[1.0, 2.0], n=[0.1, 0.2], T=[1.0, 1.0], n_err=[0.1, -0.1],
                   area_density=1.0, heat_input=1.0)
    with pytest.raises(gh.InputError, match="not a finite number"):
        gh.Dataset("d", z=[1.0, float("nan")], n=[0.1, 0.2], T=[1.0, 1.0], area_density=1.0,
                   heat_input=1.0)
    with pytest.raises(gh.InputError, match="give `T`, or both `T_z` and `T_x`"):
        gh.Dataset("d", z=[1.0, 2.0], n=[0.1, 0.2], area_density=1.0, heat_input=1.0)
    with pytest.raises(gh.InputError, match="no \\[\\[dataset\\]\\] given"):
        gh.fit(datasets=[], closure=gh.Closure("lun", restitution=0.9))
    with pytest.raises(gh.InputError, match="noise"):
        gh.synth(gh.solve(scene), heights=[1.0], noise=1.5)
