"""Issue 31 (hardening, round two), the Python items: Ctrl-C in long calls (14), unphysical
states through Python's warnings module and masked input (16), the API gaps of a first hour
(17) and the packaging (18). Each test names its item."""

import os
import pickle
import struct
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import granhydro as gh
from conftest import REPO

N60 = REPO / "examples" / "n60g15.toml"


def run_child(code, timeout=300):
    """Runs `code` in a fresh interpreter (a new process: nothing of numpy loaded yet)."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, cwd=REPO)


# -- item 14: Ctrl-C ---------------------------------------------------------------------------

INTERRUPT = """
    import os, signal, threading, time
    import granhydro as gh

    def interrupt_after(seconds):
        threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT)).start()
"""


def test_ctrl_c_stops_a_sweep_promptly_without_a_panic():
    # 4 000 beds on one thread take tens of seconds; the interrupt at 1 s must end the call
    # within a few seconds, as KeyboardInterrupt, in a process where numpy was not yet used
    run = run_child(INTERRUPT + f"""
    s = gh.Sweep(scene={str(N60)!r}, axes={{"heat_input": {{"log": [0.5, 50], "points": 1000}},
                 "restitution": [0.8, 0.85, 0.9, 0.95]}})
    assert len(s) == 4000
    interrupt_after(1.0)
    start = time.perf_counter()
    try:
        s.run(threads=1)
        print("finished", time.perf_counter() - start)
    except KeyboardInterrupt:
        print("interrupted", time.perf_counter() - start)
    """)
    assert "PanicException" not in run.stderr, run.stderr
    words = run.stdout.split()
    assert words and words[0] == "interrupted", run.stdout + run.stderr
    assert float(words[1]) < 4.0


def test_ctrl_c_stops_a_large_evaluation():
    run = run_child(INTERRUPT + """
    import numpy as np
    c = gh.Closure("garzo-dufty", restitution=0.9)
    n = np.linspace(0.01, 1.0, 8_000_000)
    start = time.perf_counter()
    c.evaluate(n, 1.0)
    full = time.perf_counter() - start
    interrupt_after(0.05)
    start = time.perf_counter()
    try:
        c.evaluate(n, 1.0)
        print("finished", full, time.perf_counter() - start)
    except KeyboardInterrupt:
        print("interrupted", full, time.perf_counter() - start)
    """)
    assert "PanicException" not in run.stderr, run.stderr
    words = run.stdout.split()
    assert words and words[0] == "interrupted", run.stdout + run.stderr
    # the one call stops well before its end (without the check the interrupt would be raised
    # only once the call had returned, after `full`)
    full, interrupted = float(words[1]), float(words[2])
    assert interrupted < 0.05 + 0.5 * full, (full, interrupted)


# -- item 16: warnings and masks ---------------------------------------------------------------

def test_an_unphysical_profile_warns_through_the_warnings_module():
    with pytest.warns(gh.GranhydroWarning, match="above its range") as record:
        p = gh.solve(N60, closure="sela-goldhirsch")
    assert p.warnings and {str(w.message) for w in record} >= set(p.warnings)
    assert issubclass(gh.GranhydroWarning, UserWarning)
    # a valid bed is silent
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gh.solve(N60)
    # and warnings as errors make it an exception, as the module's filters say
    with warnings.catch_warnings():
        warnings.simplefilter("error", gh.GranhydroWarning)
        with pytest.raises(gh.GranhydroWarning):
            gh.solve(N60, closure="sela-goldhirsch")


def test_evaluate_above_random_close_packing_warns():
    c = gh.Closure("garzo-dufty", restitution=0.9)
    assert 1.2 < c.packing_density < 1.3
    with pytest.warns(gh.GranhydroWarning, match="above the packing density"):
        coefficients = c.evaluate([0.5, 1.3], 1.0)
    assert coefficients.f[1] > 50
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c.evaluate([0.5, 1.2], 1.0)


def test_a_masked_input_is_masked_in_every_output_and_not_evaluated():
    c = gh.Closure("garzo-dufty", restitution=0.9)
    # the masked state (n* = -1) would be refused if it were evaluated
    n = np.ma.MaskedArray([0.1, -1.0, 0.3], mask=[False, True, False])
    out = c.evaluate(n, np.array([1.0, 1.0, 2.0]))
    plain = c.evaluate([0.1, 0.3], [1.0, 2.0])
    for key, value in out.as_dict().items():
        assert isinstance(value, np.ma.MaskedArray), key
        assert value.mask.tolist() == [False, True, False], key
        assert value.compressed().tolist() == np.ma.getdata(plain.as_dict()[key]).tolist()
    # a masked temperature masks its state too, broadcast
    out = c.evaluate([[0.1], [0.2]], np.ma.MaskedArray([1.0, 0.0], mask=[False, True]))
    assert out.f.shape == (2, 2) and out.f.mask.tolist() == [[False, True], [False, True]]


# -- item 17: the API of a first hour ----------------------------------------------------------

def test_a_closure_name_over_a_scene_or_study_keeps_its_restitution():
    p = gh.solve(N60, closure="lun")
    assert p.closure.name == "lun" and p.closure.restitution == 0.87
    scene = gh.Scene(N60, closure="elastic-enskog")
    assert scene.closure.name == "elastic-enskog" and scene.closure.restitution == 0.87
    study = REPO / "examples" / "study" / "study.toml"
    fitted = gh.fit(study, closure="lun", tolerance=1e-6)
    assert fitted.closure == "lun" and fitted.converged


def test_fit_of_data_sets_with_closures_needs_no_closure():
    p = gh.solve(N60)
    data = gh.synth(p, heights=0.7 + 0.27 * np.arange(30), noise=0.03, seed=2, floor=0.5)
    bed = gh.Dataset("N60 G15", z=data["z"], n=data["n"], T=data["T"], n_err=data["n_err"],
                     T_err=data["T_err"], area_density=3.42, heat_input=3.0, floor=0.4)
    both = gh.fit(datasets=[bed], closures=["garzo-dufty", "lun"])
    assert [f.closure for f in both] == ["garzo-dufty", "lun"]
    assert abs(both[0].parameters["restitution"] - 0.87) < 0.05
    one = gh.fit(datasets=[bed], closure="garzo-dufty", restitution=0.8)
    # another start, the same minimum
    assert abs(one.parameters["restitution"] - both[0].parameters["restitution"]) < 1e-4
    with pytest.raises(gh.InputError, match="restitution is missing"):
        gh.fit(datasets=[bed], closure="garzo-dufty", fit_restitution=False)
    with pytest.raises(gh.InputError, match="closure is missing"):
        gh.fit(datasets=[bed])


def test_profile_at_clips_or_fills_outside_the_profile():
    p = gh.solve(N60)
    top = p.summary["resolved_top_height"]
    with pytest.raises(gh.InputError, match="clip=True or fill="):
        p.at([1.0, top + 1])
    filled = p.at([1.0, top + 1, -1.0], fill=0.0)
    assert filled["n"][0] == p.at(1.0)["n"] and filled["n"][1:].tolist() == [0.0, 0.0]
    assert filled["z"].tolist() == [1.0, top + 1, -1.0]
    clipped = p.at([-1.0, top + 1], clip=True)
    assert clipped["z"].tolist() == [0.0, top]
    assert clipped["n"][0] == p.n[0] and clipped["T"][1] == p.at(top)["T"]
    with pytest.raises(gh.InputError, match="not both"):
        p.at(1.0, fill=0.0, clip=True)


def test_equal_scenes_are_equal():
    a, b = gh.Scene(N60), gh.Scene(N60)
    assert a == b and hash(a) == hash(b) and a == pickle.loads(pickle.dumps(a))
    assert a != gh.Scene(N60, heat_input=3.0) and a != "n60g15"
    assert len({a, b}) == 1


def test_arrays_handed_out_are_read_only():
    c = gh.Closure("garzo-dufty", restitution=0.9).evaluate([0.1, 0.2], 1.0)
    for key, value in c.as_dict().items():
        with pytest.raises(ValueError):
            value[0] = -5
        assert value[0] != -5, key
    p = gh.solve(N60)
    for array in [p.z, p.n, p.T, p.at([1.0, 2.0])["n"]]:
        with pytest.raises(ValueError):
            array[0] = -5


def test_mu_is_a_masked_array_whatever_the_values():
    c = gh.Closure("brey-dufty-kim-santos", restitution=0.9)
    assert isinstance(c.evaluate([0.1], 1.0).mu, np.ma.MaskedArray)
    mu = c.evaluate([0.0, 0.1], 1.0).mu
    assert isinstance(mu, np.ma.MaskedArray) and mu.mask.tolist() == [True, False]


def test_a_typo_in_a_scene_dict_names_the_key_without_a_position():
    with pytest.raises(gh.InputError) as err:
        gh.Scene({"closure": {"type": "garzo-dufty", "restitution": 0.9}, "area_density": 3.42,
                  "heat_inptu": 3.4})
    message = str(err.value)
    assert "heat_inptu" in message and "did you mean `heat_input`" in message
    assert "line" not in message and "column" not in message


# -- item 18: packaging ------------------------------------------------------------------------

def test_the_study_beds_ship_with_the_package():
    assert gh.examples.names() == ["n45g15", "n60g15", "n80g15", "n60g18"]
    scene = gh.examples.scene("n60g15")
    assert scene == gh.Scene(N60)
    assert gh.solve(scene).summary["peak_density"] == gh.solve(N60).summary["peak_density"]
    with pytest.raises(gh.InputError, match="expected one of: n45g15"):
        gh.examples.scene("n61g15")


def elf_sections(path):
    """The section names of a 64-bit little-endian ELF file, read by its header's rules."""
    data = path.read_bytes()
    assert data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
    def header(i):
        return struct.unpack_from("<IIQQQQ", data, shoff + i * shentsize)
    names_offset = header(shstrndx)[4]
    names = []
    for i in range(shnum):
        start = names_offset + header(i)[0]
        names.append(data[start:data.index(b"\0", start)].decode())
    return names


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the ELF extension")
@pytest.mark.skipif(os.environ.get("GRANHYDRO_WHEEL_TEST") != "1",
                    reason="the installed module is a release wheel only under .ci/test "
                           "(GRANHYDRO_WHEEL_TEST=1), not under maturin develop")
def test_the_installed_extension_carries_no_debug_info():
    from pathlib import Path
    module = Path(gh._granhydro.__file__)
    sections = elf_sections(module)
    assert ".text" in sections
    assert not [s for s in sections if s.startswith((".debug", ".zdebug"))], sections
    assert module.stat().st_size < 20e6


def test_docstrings_say_where_a_repository_file_is():
    import inspect
    objects = [getattr(gh, name) for name in gh.__all__ if not name.startswith("_")]
    for obj in objects:
        members = [obj] + [m for _, m in inspect.getmembers(obj)]
        for member in members:
            text = getattr(member, "__doc__", None)
            doc = " ".join(text.split()) if isinstance(text, str) else ""
            for mention in doc.split("docs/physics/")[1:]:
                assert "repository" in mention[:120], (obj, mention[:120])
