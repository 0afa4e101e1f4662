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

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _granhydro
from ._granhydro import (
    Closure,
    Coefficients,
    Dataset,
    FitResult,
    InputError,
    Profile,
    Scene,
    SolveError,
    Sweep,
    closures,
    fit,
    solve,
    synth,
)

__all__ = [
    "Closure",
    "Coefficients",
    "Dataset",
    "FitResult",
    "InputError",
    "Profile",
    "Scene",
    "SolveError",
    "Sweep",
    "SweepResult",
    "closures",
    "fit",
    "solve",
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
    text columns are object arrays with None for an empty cell). ``keys`` lists the columns in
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


