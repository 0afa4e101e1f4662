"""Fits from Python: a quick twin experiment from arrays (synthetic data of a known bed, the
truth recovered within its standard errors), several closures at once, the example study
file, pickling."""

import pickle

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO


@pytest.fixture(scope="module")
def twin():
    truth = gh.Closure("garzo-dufty", restitution=0.87)
    profile = gh.solve(truth, area_density=3.42, heat_input=3.4)
    data = gh.synth(profile, heights=0.7 + 0.27 * np.arange(34), noise=0.03, seed=1, floor=0.6)
    return truth, data


def test_twin_experiment_recovers_the_truth(twin):
    truth, data = twin
    ds = gh.Dataset("N60 G15", z=data["z"], n=data["n"], T=data["T"], n_err=data["n_err"],
                    T_err=data["T_err"], area_density=3.42, heat_input=3.0, floor=0.5)
    again = pickle.loads(pickle.dumps(ds))
    assert np.array_equal(again.z, ds.z) and np.array_equal(again.T, ds.T)
    r = gh.fit(datasets=[ds], closure=truth.with_restitution(0.8))
    assert r.converged and r.weighted and r.warnings == []
    assert r.names == ["restitution", "N60 G15/heat_input", "N60 G15/floor"]
    for name, true in [("restitution", 0.87), ("N60 G15/heat_input", 3.4), ("N60 G15/floor", 0.6)]:
        assert abs(r.parameters[name] - true) < 3 * r.stderr[name], name
    cov, corr = r.covariance, r.correlation
    assert cov.shape == (3, 3) and np.allclose(cov, cov.T)
    assert np.allclose(np.sqrt(np.diag(cov)), [r.stderr[n] for n in r.free])
    assert np.allclose(np.diag(corr), 1.0)
    assert r.dof == 2 * len(data["z"]) - 3 and r.chi2 == pytest.approx(r.reduced_chi2 * r.dof)
    assert r.aic < r.bic and 0 < r.p_value < 1
    assert r.fitted_closure.restitution == r.parameters["restitution"]
    (model,) = r.profiles
    assert model.heat_input == r.parameters["N60 G15/heat_input"]
    assert r.datasets[0]["floor"] == r.parameters["N60 G15/floor"]
    back = pickle.loads(pickle.dumps(r))
    assert back.parameters == r.parameters and np.array_equal(back.covariance, cov)


def test_split_temperatures_and_several_closures(twin):
    truth, data = twin
    # T_z = T_x = T: the same data as T, as a NMR measurement gives them
    ds = gh.Dataset("bed", z=data["z"], n=data["n"], T_z=data["T"], T_x=data["T"],
                    n_err=data["n_err"], T_z_err=data["T_err"], T_x_err=data["T_err"],
                    area_density=3.42, heat_input=3.0, floor=0.5)
    assert np.allclose(ds.T, data["T"], rtol=1e-15)
    fits = gh.fit(datasets=[ds], closure=truth.with_restitution(0.8),
                  closures=["garzo-dufty", "elastic-enskog"])
    assert [f.closure for f in fits] == ["garzo-dufty", "elastic-enskog"]
    # the true theory fits better
    assert fits[0].aic < fits[1].aic


def test_study_file():
    r = gh.fit(REPO / "examples" / "study" / "study.toml")
    assert r.closure == "garzo-dufty" and r.converged
    assert len(r.datasets) == 4 and len(r.profiles) == 4
    assert r.p_value > 1e-3 and r.warnings == []
