"""Issue 32, items 1 and 2: the event-driven simulation from Python (`granhydro.simulate`), the
built-in simulation files, checkpoints, Ctrl-C, ensembles combined (`granhydro.combine`) and run
on a Dask LocalCluster, each run equal to its serial self."""

import csv
import json
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO


def short_bed(duration=1.0):
    """The study's N60 Γ15 bed, shortened: 0.5 s warm-up and `duration` s measured."""
    spec = gh.examples.simulation("n60g15")
    spec["run"].update(warmup_s=0.5, duration_s=duration)
    return spec


def without_wall_time(summary):
    return {k: v for k, v in summary.items() if k != "wall_seconds"}


def cli():
    """The CLI binary of the same build (`GRANHYDRO_CLI`, set by .ci/test to the one its Rust
    tests built), or None: the comparison with it is skipped rather than made against a
    binary of another build."""
    path = os.environ.get("GRANHYDRO_CLI")
    return path if path and os.path.exists(path) else None


def test_the_study_beds_ship_as_simulation_files():
    assert gh.examples.simulations() == ["n45g15", "n60g15", "n80g15", "n60g18"]
    spec = gh.examples.simulation("N60G18")
    assert spec["particles"] == 60 and spec["floor"]["gamma"] == 18.0
    spec["particles"] = 1
    assert gh.examples.simulation("n60g18")["particles"] == 60  # a fresh copy each time
    with pytest.raises(gh.InputError, match="expected one of: n45g15"):
        gh.examples.simulation("n61g15")


def test_simulate_returns_the_clis_results(tmp_path):
    spec = short_bed()
    r = gh.simulate(spec, seed=3)
    assert r.summary["collisions"]["total"] > 10_000
    assert abs(r.summary["impulse_balance_error"]) < 0.1
    p = r.profile
    assert set(p) >= {"z", "n", "n_err", "T_z", "T_x", "T", "T_th", "T_z_th"}
    assert p["z"].shape == p["n"].shape and (np.diff(p["z"]) > 0).all()
    # the profile holds the bed's grains: ∫ n dz over the density area = N
    area = np.pi / 4 * (spec["container"]["density_diameter_mm"] / spec["grain_diameter_mm"]) ** 2
    mass = float(np.sum(np.ma.getdata(p["n"])) * 0.27 * area)
    assert abs(mass - 60) < 60 * (r.summary["profile_fraction_above"] + 0.02)
    with pytest.raises(ValueError):
        p["n"][0] = 1.0
    assert r.phases["bins"] == 20 and len(r.phases["center_of_mass"]) == 20
    assert r.velocities["v_z_pdf"].shape == (len(r.velocities["z_low"]),
                                             len(r.velocities["velocity"]))
    assert r.series["momentum"].shape == (len(r.series["time"]), 3)
    back = pickle.loads(pickle.dumps(r))
    assert back.summary == r.summary and (back.profile["T"] == r.profile["T"]).all()
    binary = cli()
    if binary is None:
        pytest.skip("no granhydro binary to compare with")
    file = tmp_path / "bed.json"
    file.write_text(json.dumps(spec))
    out = tmp_path / "out"
    subprocess.run([str(binary), "simulate", str(file), "--seed", "3", "--output", str(out)],
                   check=True, capture_output=True)
    summary = json.loads((out / "summary.json").read_text())
    assert without_wall_time(summary) == without_wall_time(r.summary)
    rows = list(csv.DictReader((out / "profile.csv").open()))
    by_z = {round(float(z), 6): i for i, z in enumerate(p["z"])}
    for row in rows:
        i = by_z[round(float(row["z"]), 6)]
        assert f"{p['n'][i]:.8e}" == f"{float(row['n']):.8e}"
        assert f"{p['T_th'][i]:.8e}" == f"{float(row['T_th']):.8e}"


def test_overrides_merge_into_the_file_and_bad_keys_are_named():
    r = gh.simulate(short_bed(0.3), floor={"gamma": 18.0}, seed=1)
    assert r.summary["power_input"] > 0
    # the file with the same keys overridden is the same run
    from_file = gh.simulate(REPO / "examples" / "sim" / "n60g15.toml",
                            run={"warmup_s": 0.5, "duration_s": 0.3, "seed": 1},
                            floor={"gamma": 18.0})
    assert without_wall_time(from_file.summary) == without_wall_time(r.summary)
    with pytest.raises(gh.InputError, match="gama"):
        gh.simulate(short_bed(0.3), floor={"gama": 18.0})
    with pytest.raises(gh.InputError, match="gamma"):
        gh.simulate(short_bed(0.3), floor={"gamma": 1e4})
    with pytest.raises(gh.InputError, match="simulation file path or a dict"):
        gh.simulate(42)


def test_a_checkpoint_resumes_and_refuses_another_seed(tmp_path):
    spec = short_bed(0.5)
    file = tmp_path / "state.json"
    first = gh.simulate(spec, seed=2, checkpoint=file)
    assert file.exists() and json.loads(file.read_text())["format"] == 1
    # the finished run resumes at its end: the same results
    again = gh.simulate(spec, seed=2, checkpoint=file)
    assert without_wall_time(again.summary) == without_wall_time(first.summary)
    with pytest.raises(gh.InputError, match="another simulation file or seed"):
        gh.simulate(spec, seed=3, checkpoint=file)


def test_ctrl_c_stops_a_simulation():
    code = f"""
        import os, signal, threading, time
        import granhydro as gh
        spec = gh.examples.simulation("n60g15")
        spec["run"].update(warmup_s=1.0, duration_s=3000.0)
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            gh.simulate(spec)
            print("finished", time.perf_counter() - start)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - start)
    """
    run = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, timeout=600)
    words = run.stdout.split()
    assert words and words[0] == "interrupted", run.stdout + run.stderr
    assert float(words[1]) < 3.0
    assert "PanicException" not in run.stderr


def test_combined_runs_pool_their_blocks():
    runs = [gh.simulate(short_bed(), seed=k) for k in (1, 2, 3, 4)]
    e = gh.combine(runs)
    assert e.summary["seeds"] == [1, 2, 3, 4] and len(e.summary["runs"]) == 4
    q = [r.summary["heat_input"] for r in runs]
    assert e.summary["heat_input"] == pytest.approx(np.mean(q), rel=1e-15)
    assert e.summary["heat_input_err"] == pytest.approx(np.std(q, ddof=1) / 2, rel=1e-12)
    # the same blocks per run: the pooled mean is the runs' mean, the errors about half of one
    # run's
    one = runs[0].profile
    k = int(np.argmax(np.ma.getdata(one["n"])))
    assert e.profile["z"][k] == one["z"][k]
    assert e.profile["n"][k] == pytest.approx(np.mean([r.profile["n"][k] for r in runs]),
                                              rel=1e-12)
    has = np.ma.getdata(one["n_err"]) > 0
    ratio = np.median(np.ma.getdata(e.profile["n_err"])[: len(one["z"])][has]
                      / np.ma.getdata(one["n_err"])[has])
    assert 0.3 < ratio < 0.75
    other = gh.simulate(short_bed(0.3), seed=1, run={"bin_width": 0.5})
    with pytest.raises(gh.InputError, match="not of one bed"):
        gh.combine([runs[0], other])
    with pytest.raises(gh.InputError, match="not of one bed"):
        gh.combine([runs[0], gh.simulate(short_bed(), seed=9, particles=45)])
    with pytest.raises(gh.InputError, match="given twice"):
        gh.combine([runs[0], runs[0]])
    assert pickle.loads(pickle.dumps(e)).summary == e.summary
    back = pickle.loads(pickle.dumps(runs[0]))
    with pytest.raises(ValueError):
        back.profile["n"][0] = 1.0


def test_an_ensemble_on_a_local_cluster_equals_the_serial_runs():
    distributed = pytest.importorskip("distributed")
    import granhydro.dask as ghd

    spec = short_bed(0.5)
    serial = [gh.simulate(spec, seed=k) for k in (1, 2)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = ghd.simulate(client, spec, seeds=[1, 2])
    assert len(remote) == 2
    for a, b in zip(serial, remote):
        assert without_wall_time(a.summary) == without_wall_time(b.summary)
        for key in a.profile:
            assert np.ma.getdata(a.profile[key]).tolist() == \
                np.ma.getdata(b.profile[key]).tolist(), key
    assert gh.combine(remote).summary["heat_input"] == gh.combine(serial).summary["heat_input"]
