"""The study's beds, built in: the scenes of the CLI's ``--example NAME`` (the repository's
``examples/*.toml``), so that no file of the repository is needed.

N45, N60 and N80 grains at Γ = 15 and N60 at Γ = 18 (Huan et al., Phys. Rev. E 69, 041302
(2004), Table I): their area densities n_A*, Garzó–Dufty at the study's fitted ε = 0.87 and
the heat inputs q0* of its joint fit.

    >>> import granhydro as gh
    >>> gh.examples.names()
    ['n45g15', 'n60g15', 'n80g15', 'n60g18']
    >>> p = gh.solve(gh.examples.scene("n60g15"))
"""

from __future__ import annotations

from typing import List

from . import _granhydro
from ._granhydro import Scene

__all__ = ["names", "scene"]


def names() -> List[str]:
    """The names of the built-in scenes, in the study's order."""
    return list(_granhydro._examples())


def scene(name: str) -> Scene:
    """The built-in scene ``name`` (case-insensitive; one of :func:`names`) as a
    :class:`granhydro.Scene`; an unknown name raises ``InputError`` listing the valid ones."""
    return _granhydro._example(name)
