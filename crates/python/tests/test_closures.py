"""Closures from Python: the catalogue, the reference tables (the same CSVs the Rust harness
checks, data/reference/closures/), broadcasting, errors and pickling."""

import pickle

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO

TABLES = {
    "garzo-dufty": "garzo_dufty.csv",
    "lun": "lun.csv",
    "sela-goldhirsch": "sela_goldhirsch.csv",
    "elastic-enskog": "elastic_enskog.csv",
    "brey-dufty-kim-santos": "brey_dufty_kim_santos.csv",
}


def test_catalogue_lists_every_closure_with_paper_and_parameters():
    names = {c["name"]: c for c in gh.closures()}
    assert set(names) == set(TABLES)
    gd = names["garzo-dufty"]
    assert gd["dense"] and "Garz" in gd["paper"]
    # a parameter listed with a value has that default; a required one is listed as required
    assert gd["parameters"] == {"pair_correlation": "carnahan-starling"}
    assert gd["required"] == ["restitution"]
    assert names["elastic-enskog"]["parameters"]["restitution"] == 1.0
    assert gh.Closure("elastic-enskog").restitution == 1.0
    for c in gh.closures():
        gh.Closure(c["name"], **{key: 0.9 for key in c["required"]})
    assert not names["brey-dufty-kim-santos"]["dense"]
    assert gd["validity"]["max_solid_fraction"] == 0.5


def test_a_missing_parameter_says_which_and_how_to_give_it():
    # issue 31, item 17: closures() listed restitution 1.0 as a default, Closure() then said
    # "missing field"
    with pytest.raises(gh.InputError) as err:
        gh.Closure("garzo-dufty")
    assert err.value.kind == "missing_parameter"
    assert err.value.fields == {"closure": "garzo-dufty", "parameter": "restitution"}
    assert "needs `restitution`" in str(err.value)


def test_the_same_mistake_has_the_same_kind():
    # issue 31, item 17: Closure(..., restitution=1.5) was kind "closure" with no fields
    with pytest.raises(gh.InputError) as built:
        gh.Closure("garzo-dufty", restitution=1.5)
    with pytest.raises(gh.InputError) as changed:
        gh.Closure("garzo-dufty", restitution=0.9).with_restitution(1.5)
    assert built.value.kind == changed.value.kind == "invalid_restitution"
    assert built.value.fields == changed.value.fields == {"value": 1.5}


@pytest.mark.parametrize("name", sorted(TABLES))
def test_reference_table_to_1e_12(name):
    path = REPO / "data" / "reference" / "closures" / TABLES[name]
    lines = [l for l in path.read_text().splitlines() if l and not l.startswith("#")]
    header = lines[0].split(",")
    assert header == ["restitution", "n", "T", "f", "dfdn", "pc", "kappa", "mu"]
    values = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    table = {key: values[:, j] for j, key in enumerate(header)}
    assert len(values) > 200
    worst = 0.0
    for e in np.unique(table["restitution"]):
        pick = table["restitution"] == e
        rows = {key: column[pick] for key, column in table.items()}
        c = gh.Closure(name, restitution=float(e)).evaluate(rows["n"], rows["T"])
        for key in ("f", "dfdn", "pc", "kappa", "mu"):
            got, want = np.asarray(getattr(c, key)), rows[key]
            err = np.where(got == want, 0.0,
                           np.abs(got - want) / np.maximum(np.abs(want), np.finfo(float).tiny))
            worst = max(worst, err.max())
    assert worst <= 1e-12, worst


def test_evaluate_broadcasts_like_numpy():
    c = gh.Closure("garzo-dufty", restitution=0.87, pair_correlation="carnahan-starling")
    n = np.linspace(0.05, 0.9, 6).reshape(2, 3)
    T = np.array([0.5, 1.0, 2.0])
    out = c.evaluate(n, T)
    assert out.f.shape == (2, 3) and out.kappa.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            one = c.evaluate(n[i, j], T[j])
            assert one.kappa.shape == ()
            assert float(one.kappa) == out.kappa[i, j]
            assert float(one.pc) == out.pc[i, j]
    f, dfdn, pc, kappa, mu, n_mu = out  # unpacks in the documented order
    assert np.array_equal(n_mu, out.n_mu)
    # hard spheres: κ ∝ √T and P_c ∝ T^{3/2} at fixed n
    hot = c.evaluate(n, 4.0 * T)
    assert np.allclose(hot.kappa, 2.0 * out.kappa, rtol=1e-13)
    assert np.allclose(hot.pc, 8.0 * out.pc, rtol=1e-13)


def test_mu_is_masked_where_infinite_never_inf():
    c = gh.Closure("brey-dufty-kim-santos", restitution=0.8)
    out = c.evaluate([0.0, 0.01], 1.0)
    assert isinstance(out.mu, np.ma.MaskedArray)
    assert out.mu.mask.tolist() == [True, False]
    assert np.all(np.isfinite(out.n_mu))


def test_a_state_outside_the_domain_is_an_input_error_naming_its_index():
    c = gh.Closure("lun", restitution=0.9)
    with pytest.raises(gh.InputError) as err:
        c.evaluate([0.1, 0.2, 2.0], [1.0, 1.0, 1.0])
    assert err.value.kind == "beyond_packing"
    assert "state 2" in str(err.value)
    assert err.value.density == 2.0
    with pytest.raises(gh.InputError) as err:
        c.evaluate(0.1, -1.0)
    assert err.value.kind == "invalid_temperature"


def test_parameters_rebuild_and_pickle():
    c = gh.Closure("garzo-dufty", restitution=0.87, pair_correlation="torquato")
    assert c.pair_correlation == "torquato" and c.restitution == 0.87
    d = c.with_restitution(0.9)
    assert d.restitution == 0.9 and d.pair_correlation == "torquato"
    assert c.with_parameter("pair_correlation", "ma-ahmadi").pair_correlation == "ma-ahmadi"
    back = pickle.loads(pickle.dumps(c))
    assert back == c and hash(back) == hash(c) and back != d
    assert gh.Closure.from_json(c.to_json()) == c
    coeffs = c.evaluate(np.array([0.1, 0.4]), 2.0)
    again = pickle.loads(pickle.dumps(coeffs))
    assert np.array_equal(again.kappa, coeffs.kappa)


def test_viscosities_broadcast_and_say_when_a_theory_has_none():
    # issue 30, item 2: the shear and bulk viscosities of the time-dependent hydrodynamics
    gd = gh.Closure("garzo-dufty", restitution=1.0)
    n = np.array([0.1, 0.5, 0.9])
    v = gd.viscosities(n, 2.0)
    phi = np.pi / 6 * n
    chi = (1 - phi / 2) / (1 - phi) ** 3
    eta0 = 5 / 16 * np.sqrt(2.0 / np.pi)
    # revised Enskog of elastic spheres (Chapman & Cowling)
    shear = eta0 * (1 / chi + 3.2 * phi + 2.56 * (1 + 12 / np.pi) * phi ** 2 * chi)
    np.testing.assert_allclose(v["shear"], shear, rtol=1e-14)
    np.testing.assert_allclose(v["bulk"], 4 / 9 * np.sqrt(np.pi) * n ** 2 * chi * np.sqrt(2.0),
                               rtol=1e-14)
    assert v["shear"].shape == (3,) and not v["shear"].flags.writeable
    with pytest.raises(gh.InputError) as err:
        gh.Closure("sela-goldhirsch", restitution=0.9).viscosities(0.1, 1.0)
    assert err.value.kind == "not_supplied" and "garzo-dufty" in err.value.fields["supplied"]
