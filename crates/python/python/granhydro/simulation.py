"""The event-driven simulation of a vibrated bed from Python: :func:`simulate` runs the engine
of ``granhydro simulate`` (hard spheres with the study's restitutions on a floor that moves
with the drive, in a tube; the repository's crates/sim) and returns what it measured as numpy
arrays.

Units are those of the hydrodynamic model (m = d = g = 1): heights in grain diameters d above
the floor's mean surface (grain centres), densities n* in d⁻³, temperatures in m g d,
velocities in (g d)^{1/2}, times in (d/g)^{1/2}; ``summary["units"]`` converts to SI.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _granhydro

__all__ = ["EnsembleResult", "SimulationResult", "combine", "simulate"]


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _column(values: Sequence[Optional[float]]) -> Any:
    """A column as a read-only float array, masked where the simulation has no value (a bin no
    grain visited, an error with too few blocks)."""
    mask = np.array([v is None for v in values], dtype=bool)
    data = _read_only(np.array([0.0 if v is None else v for v in values], dtype=float))
    if mask.any():
        return np.ma.MaskedArray(data, mask=_read_only(mask))
    return data


#: The profile's columns: the key in Python, the field of the simulation's profiles.
_PROFILE = [("z", "z"), ("n", "n"), ("n_err", "n_err"), ("T_z", "t_z"), ("T_x", "t_x"),
            ("T", "t"), ("T_z_err", "t_z_err"), ("T_x_err", "t_x_err"), ("T_err", "t_err"),
            ("v_z_mean", "v_z_mean")]

#: The thermal columns on a vibrating floor (the phase-resolved sums' T_z,th and T_th).
_THERMAL = [("T_z_th", "t_z_th"), ("T_th", "t_th"), ("T_z_th_err", "t_z_th_err"),
            ("T_th_err", "t_th_err")]


def _profile(profiles: Optional[Mapping[str, Any]],
             phases: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
    if profiles is None:
        return {}
    out = {key: _column(profiles[field]) for key, field in _PROFILE}
    if phases is not None:
        # the phase sums share the profile's height bins
        by_height = dict(zip(phases["z"], phases["thermal"]))
        thermal = [by_height.get(z) for z in profiles["z"]]
        for key, field in _THERMAL:
            out[key] = _column([None if t is None else t[field] for t in thermal])
    return out


def _phases(phases: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
    if phases is None:
        return {}
    cells = phases["cells"]
    out = {key: _column([c[field] for c in cells])
           for key, field in [("z", "z"), ("phase", "phase"), ("n", "n"), ("n_err", "n_err"),
                              ("u_z", "u_z"), ("u_z_err", "u_z_err"), ("T_z", "t_z"),
                              ("T_x", "t_x"), ("samples", "samples")]}
    out["center_of_mass"] = _column(phases["center_of_mass"])
    out["center_of_mass_err"] = _column(phases["center_of_mass_err"])
    out["period"] = phases["period"]
    out["bins"] = phases["phases"]
    return out


def _velocities(histograms: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
    if histograms is None:
        return {}
    slices = histograms["slices"]
    out: Dict[str, Any] = {
        "velocity": _column(histograms["velocity"]),
        "z_low": _column([s["z_low"] for s in slices]),
        "z_high": _column([s["z_high"] for s in slices]),
        "samples": _read_only(np.array([s["samples"] for s in slices], dtype=np.int64)),
    }
    width = len(histograms["velocity"])
    for key in ["v_z_pdf", "v_x_pdf", "v_z_counts", "v_x_counts"]:
        dtype = np.int64 if key.endswith("counts") else float
        rows = [s[key] for s in slices]
        out[key] = _read_only(np.array(rows, dtype=dtype).reshape(len(rows), width))
    return out


def _series(series: Sequence[Mapping[str, Any]]) -> Dict[str, Any]:
    out = {key: _column([p[key] for p in series])
           for key in ["time", "temperature", "kinetic_energy", "potential_energy"]}
    out["momentum"] = _read_only(np.array([p["momentum"] for p in series],
                                          dtype=float).reshape(len(series), 3))
    return out


class SimulationResult:
    """What a simulation measured, as the CLI's output files hold it:

    - ``summary``: the dict of ``granhydro simulate --format json`` (summary.json): collisions,
      events, dissipation, the floor's balance (``power_input``, ``heat_input`` q0* =
      (P − floor loss)/area, ``impact_velocity``, the balance errors), ``phases`` (the centre
      of mass's first harmonic ``com_amplitude`` in d, ``com_phase_lag`` in rad),
      ``units`` and ``wall_seconds``;
    - ``profile``: arrays over the height bins (profile.csv): ``z``, ``n``, ``T_z``, ``T_x``,
      ``T`` (= T_z/3 + 2 T_x/3), their block errors, ``v_z_mean`` and on a vibrating floor the
      thermal ``T_z_th``, ``T_th`` (the phase-locked part of ⟨v_z²⟩ removed) with errors;
    - ``phases``: one entry per (height, phase) cell (phases.csv), ``center_of_mass`` per phase
      bin, ``period``, ``bins``;
    - ``wall``: the side wall's ``collision_rate`` and ``loss`` by height (wall.csv);
    - ``velocities``: per height slice the velocity distributions ``v_z_pdf``, ``v_x_pdf`` over
      ``velocity`` (2-D arrays, slices × bins), counts and samples;
    - ``series``: the time series at every sample (``time``, ``temperature``, energies,
      ``momentum``);
    - ``config``: the run's configuration in internal units.

    Arrays are read-only, masked where the simulation has no value; the object pickles."""

    def __init__(self, summary: Mapping[str, Any], results: Mapping[str, Any]) -> None:
        self.summary: Dict[str, Any] = dict(summary)
        self.config: Dict[str, Any] = dict(results["config"])
        self.profile: Dict[str, Any] = _profile(results.get("profiles"), results.get("phases"))
        self.phases: Dict[str, Any] = _phases(results.get("phases"))
        wall = results.get("wall")
        self.wall: Dict[str, Any] = {} if wall is None else {
            key: _column(wall[key]) for key in ["z", "collision_rate", "loss", "loss_err"]}
        self.velocities: Dict[str, Any] = _velocities(results.get("histograms"))
        self.series: Dict[str, Any] = _series(results.get("series", []))
        phases = results.get("phases")
        # what combine() needs of the run, in the simulation's own form
        self._run: Dict[str, Any] = {
            "seed": self.config["run"]["seed"],
            "summary": self.summary,
            "profiles": results.get("profiles"),
            "thermal": None if phases is None else phases["thermal"],
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        # unpickled arrays come back writable: make them read-only again
        self.__dict__.update(state)
        for value in state.values():
            if isinstance(value, dict):
                for column in value.values():
                    if isinstance(column, np.ndarray):
                        column.setflags(write=False)

    def __repr__(self) -> str:
        collisions = self.summary.get("collisions", {}).get("total")
        return (f"<granhydro.SimulationResult: {self.summary.get('measured_time')} measured, "
                f"{collisions} collisions, {len(self.profile.get('z', []))} height bins>")


class EnsembleResult:
    """Runs of one bed combined (:func:`combine`; the CLI's ``simulate --seeds``, DIR/STEM/):
    ``profile`` with the keys of :attr:`SimulationResult.profile` pooled over the runs (every
    run's blocks taken as one set, so the errors hold the spread between runs as well as the
    blocks'), ``summary`` (``seeds``, every run's summary as ``runs``, the mean and standard
    error over the runs of ``heat_input``, ``power_input``, ``impact_velocity`` as ``KEY`` and
    ``KEY_err``, ``blocks``), and ``runs`` (the results combined). Pickles."""

    def __init__(self, runs: Sequence[SimulationResult], combined: Mapping[str, Any]) -> None:
        self.runs: List[SimulationResult] = list(runs)
        self.summary: Dict[str, Any] = dict(combined["summary"])
        profiles = combined.get("profiles")
        thermal = combined.get("thermal")
        self.profile: Dict[str, Any] = _profile(
            profiles, None if thermal is None or profiles is None
            else {"z": profiles["z"], "thermal": thermal})

    def __repr__(self) -> str:
        return (f"<granhydro.EnsembleResult: {len(self.runs)} runs, heat input "
                f"{self.summary.get('heat_input')} ± {self.summary.get('heat_input_err')}>")


def combine(results: Sequence[SimulationResult]) -> EnsembleResult:
    """Runs of one bed (the same simulation file, different seeds) combined as ``granhydro
    simulate --seeds`` combines them; runs whose files differ in more than the seed, or a seed
    given twice, are refused (``InputError``)."""
    results = list(results)
    from . import InputError

    def bed(r: SimulationResult) -> str:
        config = json.loads(json.dumps(r.config))
        config["run"].pop("seed", None)
        return json.dumps(config, sort_keys=True)

    if any(bed(r) != bed(results[0]) for r in results[1:]):
        raise InputError("combine: the runs are not of one bed: their simulation files differ "
                         "in more than the seed")
    seeds = [r.config["run"]["seed"] for r in results]
    if len(set(seeds)) != len(seeds):
        raise InputError(f"combine: a seed is given twice ({seeds}): the same run counted twice "
                         "would shrink the errors")
    combined = _granhydro._combine([json.dumps(r._run) for r in results])
    return EnsembleResult(results, json.loads(combined))


def simulate(spec: Union[str, "os.PathLike[str]", Mapping[str, Any]], *,
             seed: Optional[int] = None,
             checkpoint: Union[str, "os.PathLike[str]", None] = None,
             **overrides: Any) -> SimulationResult:
    """Runs the event-driven simulation of a simulation file (a path: TOML, or JSON for a name
    ending in ``.json``; or a dict of its keys, e.g. ``granhydro.examples.simulation("n60g15")``)
    to the end of its schedule (``run.warmup_s`` + ``run.duration_s``) and returns what it
    measured (:class:`SimulationResult`).

    ``overrides`` are keys of the file: a top-level key replaces the file's
    (``particles=80``), a table given as a dict is merged key by key
    (``floor={"gamma": 18}``, ``run={"duration_s": 2.0}``). ``seed`` replaces ``run.seed``.
    With ``checkpoint`` the state is saved there at every tenth of the run, and a run that finds
    the file resumes from it (it must come from the same spec and seed), exactly as
    ``granhydro simulate --checkpoint`` does: the same stops, so the result equals the CLI's.

    The GIL is released while the simulation runs; Ctrl-C stops it within about a tenth of a
    second (``KeyboardInterrupt``). Bad input raises ``InputError``; a run that stops (an
    inelastic collapse) ``SolveError`` of kind ``simulation``."""
    summary, results = _granhydro._simulate(
        spec, dict(overrides), seed,
        None if checkpoint is None else os.fspath(checkpoint))
    return SimulationResult(json.loads(summary), json.loads(results))
