"""Sweeps from Python: the rows of a sweep file and of a sweep built in memory, on one
thread and on all, in chunks; columns as arrays, the CSV text of `granhydro sweep`."""

import pickle

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO


def test_sweep_file_columns_and_rows():
    s = gh.Sweep(REPO / "examples" / "sweeps" / "restitution-heat.toml")
    assert len(s) == 1152
    beds = list(range(0, 1152, 9))
    r = s.run(beds)
    assert len(r) == len(beds) and r.keys == s.columns
    assert r["bed"].tolist() == beds
    assert set(r["outcome"]) <= {"profile", "reaches_packing", "no_free_surface", "unresolved",
                                 "collapse", "flux_underflow"}
    ok = r["outcome"] == "profile"
    assert ok.any() and (~ok).any()
    peak = r["peak_density"]
    assert isinstance(peak, np.ma.MaskedArray)
    assert np.array_equal(peak.mask, ~ok)
    assert np.all(np.isfinite(peak.compressed()))
    assert r.units["peak_density"] and r.csv().startswith(s.csv_header)
    assert all(line.startswith(f"{b},") for b, line in zip(beds, r.lines))


def test_in_memory_sweep_threads_chunks_and_pickling():
    scene = gh.Scene(REPO / "examples" / "n60g15.toml")
    s = gh.Sweep(scene=scene, axes={"heat_input": np.geomspace(0.3, 30.0, 12),
                                     "restitution": np.array([0.8, 0.9])},
                 closures=["garzo-dufty", "lun"])
    assert len(s) == 48
    all_threads = s.run()
    one = s.run(threads=1)
    assert one == all_threads
    parts = [s.run(range(i, 48, 5)) for i in range(5)]
    assert gh.SweepResult.concat(parts) == all_threads
    joined = gh.SweepResult.concat(parts)
    for key in all_threads.keys:
        a, b = all_threads[key], joined[key]
        assert np.array_equal(np.ma.getdata(a), np.ma.getdata(b)), key
        assert np.array_equal(np.ma.getmaskarray(a), np.ma.getmaskarray(b)), key
    back = pickle.loads(pickle.dumps(s))
    assert back.run(range(10)) == s.run(range(10))
    assert pickle.loads(pickle.dumps(all_threads)) == all_threads
    # the values on the axes, as given
    assert sorted(set(all_threads["restitution"])) == [0.8, 0.9]
    # a bed's row is the profile of its scene
    k = 17
    row = {key: all_threads[key][k] for key in all_threads.keys}
    p = gh.solve(gh.Closure(row["closure"], restitution=float(row["restitution"])),
                 area_density=3.42, heat_input=float(row["heat_input"]))
    assert row["outcome"] == "profile" and row["peak_density"] == p.summary["peak_density"]
    with pytest.raises(gh.InputError):
        s.run([48])


def test_sweep_function_and_pandas():
    r = gh.sweep(scene=REPO / "examples" / "n60g15.toml",
                 axes={"heat_input": {"log": [1.0, 10.0], "points": 3}})
    assert len(r) == 3
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert list(df.columns) == r.keys and len(df) == 3
    assert isinstance(df, pd.DataFrame)


def test_an_outcome_is_spelled_as_the_solve_errors_kind():
    # issue 31, item 17: sweep outcomes said reaches-packing where SolveError.kind says
    # reaches_packing; the CSV lines keep the CLI's spelling
    scene = REPO / "examples" / "n60g15.toml"
    r = gh.sweep(scene=scene, axes={"heat_input": [3.4, 0.05]})
    assert r["outcome"][0] == "profile"
    with pytest.raises(gh.SolveError) as err:
        gh.solve(scene, heat_input=0.05)
    assert r["outcome"][1] == err.value.kind != "profile"
    assert err.value.kind.replace("_", "-") in r.lines[1]
