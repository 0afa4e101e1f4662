"""The study's beds, built in: the scenes of the CLI's ``--example NAME`` (the repository's
``examples/*.toml``) and the simulation files of the same beds (``examples/sim/*.toml``), so
that no file of the repository is needed.

N45, N60 and N80 grains at Γ = 15 and N60 at Γ = 18 (Huan et al., Phys. Rev. E 69, 041302
(2004), Table I): their area densities n_A*, Garzó–Dufty at the study's fitted ε = 0.87 and
the heat inputs q0* of its joint fit.

    >>> import granhydro as gh
    >>> gh.examples.names()
    ['n45g15', 'n60g15', 'n80g15', 'n60g18']
    >>> p = gh.solve(gh.examples.scene("n60g15"))
    >>> spec = gh.examples.simulation("n60g15")           # a dict of the file's keys
    >>> spec["run"]["duration_s"] = 2.0
    >>> r = gh.simulate(spec)
"""

from __future__ import annotations

from typing import Any, Dict, List

from . import _granhydro
from ._granhydro import Scene

__all__ = ["names", "scene", "simulation", "simulations"]


def names() -> List[str]:
    """The names of the built-in scenes, in the study's order."""
    return list(_granhydro._examples())


def scene(name: str) -> Scene:
    """The built-in scene ``name`` (case-insensitive; one of :func:`names`) as a
    :class:`granhydro.Scene`; an unknown name raises ``InputError`` listing the valid ones."""
    return _granhydro._example(name)


def simulations() -> List[str]:
    """The names of the built-in simulation files (the same beds as :func:`names`)."""
    return list(_granhydro._simulation_examples())


def simulation(name: str) -> Dict[str, Any]:
    """The built-in simulation file ``name`` (case-insensitive; one of :func:`simulations`) as
    a dict of its keys, a fresh copy to edit and pass to :func:`granhydro.simulate`: N grains
    of d = 1.84 mm and m = 4.98 mg with ε = 0.87 in the 9 mm tube on a 50 Hz sine at Γ = 15 or
    18, the restitutions the file states, 5 s warm-up and 60 s measured."""
    return _granhydro._simulation_example(name)
