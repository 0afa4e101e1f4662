"""Figures and the theory comparison from Python are the CLI's, byte for byte: the committed
files under examples/ are what the CLI writes for the same inputs (`.ci/check-figures` proves
it on every CI run), so equal bytes here mean equal bytes to the CLI."""

import json

import pytest

import granhydro as gh


def test_a_profile_figure_is_the_cli_solve_plot(repo, tmp_path):
    # examples/reproduce.sh: granhydro solve examples/n60g15.toml --z-max 12 --plot ...
    scene = gh.Scene(str(repo / "examples/n60g15.toml"))
    fig = gh.plot_profiles(scene.solve(), title=scene.title, z_max=12)
    expected = (repo / "examples/output/n60g15.svg").read_text(encoding="utf-8")
    assert fig.svg == expected
    fig.save(tmp_path / "p.svg")
    assert (tmp_path / "p.svg").read_text(encoding="utf-8") == expected
    assert fig._repr_svg_() == expected and fig == gh.Figure(expected)


def test_a_fit_figure_is_the_cli_fit_plot(repo):
    # examples/reproduce.sh: granhydro fit examples/study/study.toml
    #   --closures garzo-dufty,lun,elastic-enskog --plot examples/output/study-fit.svg
    fits = gh.fit(str(repo / "examples/study/study.toml"),
                  closures=["garzo-dufty", "lun", "elastic-enskog"])
    fig = gh.plot_fit(fits)
    assert fig.svg == (repo / "examples/output/study-fit.svg").read_text(encoding="utf-8")


def test_figure_inputs_are_checked(repo):
    scene = gh.Scene(str(repo / "examples/n60g15.toml"))
    p = scene.solve()
    with pytest.raises(gh.InputError, match="WxH"):
        gh.plot_profiles(p, size="100x100")
    with pytest.raises(gh.InputError, match="one label per profile"):
        gh.plot_profiles([p, p], labels=["one"])
    with pytest.raises(gh.InputError, match="z_max"):
        gh.plot_profiles(p, z_max=-1.0)
    with pytest.raises(gh.InputError, match="at least one"):
        gh.plot_profiles([])
    assert 'width="800"' in gh.plot_profiles(p, size=(800, 500)).svg


def test_a_fit_from_a_pickle_cannot_be_drawn(repo):
    import pickle

    f = gh.fit(str(repo / "examples/study/study.toml"))
    with pytest.raises(gh.InputError, match="pickle"):
        gh.plot_fit(pickle.loads(pickle.dumps(f)))


def test_the_report_is_the_cli_report(repo, tmp_path):
    # examples/report/run.sh: granhydro report examples/report/report.toml
    root = repo / "examples/report"
    r = gh.report(root / "report.toml")
    assert r.files["report.json"] == (root / "report.json").read_bytes()
    assert r.json == json.loads((root / "report.json").read_text(encoding="utf-8"))
    assert r.files["REPORT.md"] == (root / "REPORT.md").read_bytes()
    committed = sorted(p.name for p in (root / "figures").iterdir())
    assert sorted(r.figures) == committed
    for name, fig in r.figures.items():
        assert fig.svg == (root / "figures" / name).read_text(encoding="utf-8"), name
    fits = sorted(p.relative_to(root).as_posix() for p in (root / "fits").rglob("*")
                  if p.is_file())
    assert sorted(k for k in r.files if k.startswith("fits/")) == fits
    for k in fits:
        assert r.files[k] == (root / k).read_bytes(), k
    r.save(tmp_path / "out")
    assert (tmp_path / "out/report.json").read_bytes() == r.files["report.json"]
    assert (tmp_path / "out/figures/alpha.svg").exists()
    assert "groups" in repr(r)


def test_a_bad_report_file_is_an_input_error(tmp_path):
    bad = tmp_path / "report.toml"
    bad.write_text('[[group]]\nname = "../escape"\nbeds = ["a"]\n')
    with pytest.raises(gh.InputError, match="plain file name") as e:
        gh.report(bad)
    assert e.value.kind == "report"
    with pytest.raises(gh.InputError, match="cannot read"):
        gh.report(tmp_path / "missing.toml")
