"""granhydro: steady hydrodynamics of vibrofluidized granular beds, over a Rust core.

Kinetic-theory closures (Garzó–Dufty, Lun et al., Sela–Goldhirsch, elastic Enskog,
Brey–Dufty–Kim–Santos) evaluated over numpy arrays; steady density and temperature profiles of
a bed of grains on a vibrating floor, from

    dp/dz = -n,   dq/dz = -P_c,   q = -κ dT/dz - μ dn/dz,   p = n T f(n)

with p(0) = n_A, q(0) = q0, q(∞) = 0 (Huan, Yang, Candela, Mair & Walsworth, Phys. Rev. E 69,
041302 (2004)); the study's joint profile fit; parameter sweeps on all cores and, with
:mod:`granhydro.dask`, over a Dask cluster.

Units are those of the dimensionless model (m = d = g = 1): heights z* = z/d, densities
n* = n d³, temperatures T* = T/(m g d), area density n_A* = N d²/(π D²/4) (grains per d² of
base), heat input q0* in m (g/d)^{3/2}.

Errors: bad input raises :class:`InputError` (a ``ValueError``); a valid bed without a steady
profile, or a failed fit, raises :class:`SolveError` (a ``RuntimeError``). Both carry ``kind``
(``reaches_packing``, ``no_free_surface``, …) and the error's fields as attributes (all of
them in ``fields``); the message is the library's.

The GIL is released during solves, fits, sweeps and closure evaluations; every object is
immutable, thread-safe and pickles.
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _granhydro
from ._granhydro import (
    __version__,
    Closure,
    Coefficients,
    Dataset,
    FitResult,
    GranhydroWarning,
    InputError,
    Profile,
    Scene,
    SolveError,
    Sweep,
    TwoTemperatureProfile,
    closures,
    fit,
    solve,
    solve_floor,
    solve_model,
    synth,
)
from . import examples
from .simulation import EnsembleResult, SimulationResult, combine, simulate

__all__ = [
    "__version__",
    "Closure",
    "Coefficients",
    "Dataset",
    "EnsembleResult",
    "Figure",
    "FitResult",
    "GranhydroWarning",
    "InputError",
    "Profile",
    "Report",
    "Scene",
    "SimulationResult",
    "SolveError",
    "Sweep",
    "SweepResult",
    "TwoTemperatureProfile",
    "closures",
    "combine",
    "examples",
    "fit",
    "plot_fit",
    "plot_profiles",
    "report",
    "solve",
    "solve_floor",
    "solve_model",
    "simulate",
    "sweep",
    "synth",
]


def _restore(kind: str, state: str) -> Any:
    """Rebuilds a pickled granhydro object from its JSON state (checked by the library)."""
    return _granhydro._from_state(kind, state)


def _restore_coefficients(*arrays: Any) -> Coefficients:
    """Rebuilds pickled coefficients from their six arrays."""
    return _granhydro._coefficients(*arrays)


class SweepResult:
    """The rows of a sweep as columns: ``result["peak_density"]`` is a numpy array over the
    beds run (float64, int64 or bool, a masked array where some cells are empty, never a NaN;
    text columns are object arrays with None for an empty cell; ``outcome`` is ``profile`` or
    the library's kind of the error that stopped the bed in Python's spelling, as
    :class:`SolveError` spells it, e.g. ``reaches_packing`` where the CSV writes the CLI's
    ``reaches-packing``; a closure's refusal is ``closure``, which a ``SolveError`` names by the
    closure error's own kind). ``keys`` lists the columns in
    the order of ``granhydro sweep``'s CSV, ``units`` gives the unit of each number column,
    ``lines`` the rows as that CSV's lines (the same bytes) and ``csv()`` the whole file.
    ``to_pandas()`` gives a DataFrame (pandas installed). Pickles (plain arrays)."""

    def __init__(self, keys: Sequence[str], columns: Mapping[str, Any], lines: Sequence[str],
                 header: str, units: Mapping[str, str]):
        self.keys: List[str] = list(keys)
        self.columns: Dict[str, Any] = dict(columns)
        self.lines: List[str] = list(lines)
        self.header: str = header
        self.units: Dict[str, str] = dict(units)

    @staticmethod
    def _from_raw(sweep: Sweep, raw: Any) -> "SweepResult":
        keys, cols, lines = raw
        columns = {}
        for key, (data, mask) in zip(keys, cols):
            if isinstance(data, list):
                columns[key] = np.array(data, dtype=object)
            elif mask.any():
                columns[key] = np.ma.MaskedArray(data, mask=mask)
            else:
                columns[key] = data
        return SweepResult(keys, columns, lines, sweep.csv_header, sweep.units)

    def __getitem__(self, key: str) -> Any:
        return self.columns[key]

    def __len__(self) -> int:
        return len(self.lines)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SweepResult) and self.header == other.header \
            and self.lines == other.lines

    def __repr__(self) -> str:
        return f"<granhydro.SweepResult: {len(self)} beds, {len(self.keys)} columns>"

    def csv(self) -> str:
        """The rows as the CSV file ``granhydro sweep`` writes (header and lines)."""
        return self.header + "".join(self.lines)

    def to_pandas(self) -> Any:
        """The columns as a pandas DataFrame (masked cells as missing values)."""
        import pandas as pd

        data = {}
        for key in self.keys:
            col = self.columns[key]
            if isinstance(col, np.ma.MaskedArray):
                dtype = "Float64" if col.dtype.kind == "f" else (
                    "Int64" if col.dtype.kind in "iu" else "boolean")
                data[key] = pd.array(col.data, dtype=dtype)
                data[key][col.mask] = pd.NA
            else:
                data[key] = col
        return pd.DataFrame(data)

    @staticmethod
    def concat(parts: Sequence["SweepResult"]) -> "SweepResult":
        """Joins the results of chunks of one sweep, in bed order."""
        if not parts:
            raise InputError("concat: no results to join")
        first = parts[0]
        if any(p.header != first.header for p in parts):
            raise InputError("concat: the results come from different sweeps")
        order = np.argsort(np.concatenate([np.asarray(p.columns["bed"]) for p in parts]),
                           kind="stable")
        columns = {}
        for key in first.keys:
            cols = [p.columns[key] for p in parts]
            if any(isinstance(c, np.ma.MaskedArray) for c in cols):
                joined = np.ma.concatenate([np.ma.asarray(c) for c in cols])
                if not joined.mask.any():
                    joined = joined.data
            else:
                joined = np.concatenate(cols)
            columns[key] = joined[order]
        lines = [line for p in parts for line in p.lines]
        return SweepResult(first.keys, columns, [lines[i] for i in order], first.header,
                           first.units)


def sweep(source: Union[str, "os.PathLike[str]", None] = None, *, scene: Any = None,
          axes: Optional[Mapping[str, Any]] = None, closures: Optional[Sequence[str]] = None,
          sample: Optional[Mapping[str, int]] = None, name: Optional[str] = None,
          beds: Optional[Sequence[int]] = None, threads: Optional[int] = None) -> SweepResult:
    """Runs a parameter study on all cores: a sweep file (``source``), or a base ``scene``
    (anything :func:`solve` takes as its source) with ``axes`` (``{"heat_input":
    np.geomspace(0.1, 100, 24), "restitution": [0.8, 0.9]}``, or ranges ``{"log": [0.1, 100],
    "points": 24}``), optional ``closures`` (names) and ``sample`` (``{"latin_hypercube": 200,
    "seed": 7}``). Returns the rows as columns (:class:`SweepResult`; ``.to_pandas()`` for a
    DataFrame)."""
    if source is not None:
        s = Sweep(source)
    else:
        s = Sweep(scene=scene, axes=axes, closures=closures, sample=sample, name=name)
    return s.run(beds, threads)




def _write_whole(path: Union[str, "os.PathLike[str]"], data: bytes) -> None:
    """Writes ``data`` to ``path`` through a temporary file in the same directory renamed over
    it, so that no half-written file is ever left behind."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".granhydro-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _size(size: Union[str, Tuple[int, int], None]) -> Optional[str]:
    """A figure size as the CLI's ``WxH`` (a tuple ``(W, H)`` is accepted too)."""
    if size is None or isinstance(size, str):
        return size
    width, height = size
    return f"{int(width)}x{int(height)}"


class Figure:
    """An SVG figure, byte for byte the one the CLI draws from the same inputs. ``svg`` is the
    document; ``save(path)`` writes it whole; notebooks show it inline."""

    def __init__(self, svg: str) -> None:
        self.svg = svg

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the SVG document to ``path`` (UTF-8, written whole or not at all)."""
        _write_whole(path, self.svg.encode("utf-8"))

    def _repr_svg_(self) -> str:
        return self.svg

    def __str__(self) -> str:
        return self.svg

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Figure) and other.svg == self.svg

    def __repr__(self) -> str:
        return f"<granhydro.Figure: {len(self.svg)} characters of SVG>"


def plot_profiles(profiles: Union[Profile, Sequence[Profile]], *, title: Optional[str] = None,
                  labels: Optional[Sequence[str]] = None, z_max: Optional[float] = None,
                  size: Union[str, Tuple[int, int], None] = None) -> Figure:
    """The profile figure of ``granhydro solve --plot`` and ``compare --plot``: n*(z*) and
    T*(z*) side by side, one curve per profile (labelled by its closure unless ``labels`` are
    given), up to ``z_max`` in d (default: where 99.9 % of the grains lie, raised to show a
    temperature inversion). ``title`` defaults to the first profile's closure; the CLI's title
    for a scene is ``scene.title``. ``size`` is ``"WxH"`` or ``(W, H)`` in pixels (320–8000)."""
    if isinstance(profiles, Profile):
        profiles = [profiles]
    profiles = list(profiles)
    if title is None:
        title = profiles[0].closure.name if profiles else ""
    return Figure(_granhydro._profiles_svg(profiles, title,
                                           None if labels is None else list(labels),
                                           z_max, _size(size)))


def plot_fit(results: Union[FitResult, Sequence[FitResult]], *,
             size: Union[str, Tuple[int, int], None] = None) -> Figure:
    """The figure of ``granhydro fit --plot``: per data set the data with their error bars,
    every fitted model and the residuals (data − model)/σ. ``results`` come from one
    :func:`fit` call (``fit(study, closures=[...])`` fits several closures to one study)."""
    if isinstance(results, FitResult):
        results = [results]
    return Figure(_granhydro._fit_svg(list(results), _size(size)))


class Report:
    """The theory comparison against the event-driven simulation, as ``granhydro report``
    writes it: ``json`` (the contents of ``report.json`` as a dict), ``markdown`` (REPORT.md),
    ``figures`` (name → :class:`Figure`, the files under ``figures/``), ``files`` (every output
    file, path relative to the output directory → bytes, ``fits/GROUP/*`` included) and
    ``save(directory)``."""

    def __init__(self, files: Sequence[Tuple[str, bytes]]) -> None:
        self.files: Dict[str, bytes] = {path: bytes(data) for path, data in files}
        self.json: Dict[str, Any] = json.loads(self.files["report.json"].decode("utf-8"))
        self.markdown: str = self.files["REPORT.md"].decode("utf-8")
        self.figures: Dict[str, Figure] = {
            path[len("figures/"):]: Figure(data.decode("utf-8"))
            for path, data in self.files.items() if path.startswith("figures/")
        }

    def save(self, directory: Union[str, "os.PathLike[str]"]) -> None:
        """Writes every output file under ``directory`` (created if missing), each written
        whole."""
        root = os.fspath(directory)
        for path, data in self.files.items():
            target = os.path.join(root, *path.split("/"))
            os.makedirs(os.path.dirname(target), exist_ok=True)
            _write_whole(target, data)

    def __repr__(self) -> str:
        groups = [g.get("name") for g in self.json.get("groups", [])]
        return (f"<granhydro.Report: groups {groups}, {len(self.figures)} figures, "
                f"{len(self.files)} files>")


def report(config: Union[str, "os.PathLike[str]"]) -> Report:
    """Runs the theory comparison of a report file (``granhydro report CONFIG``: the heights a
    fit takes, joint fits of every closure with ε free and fixed, predictions from the
    simulated heat input, REPORT.md, its figures and report.json) with the GIL released, and
    returns it as a :class:`Report` (nothing is written; ``.save(directory)`` writes it)."""
    return Report(_granhydro._report(os.fspath(config)))
