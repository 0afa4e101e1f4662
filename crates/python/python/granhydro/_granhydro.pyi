"""Type stubs of the extension module (the Rust core); see the package docstring."""

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

from . import SweepResult

_Path = Union[str, "os.PathLike[str]"]
_ArrayLike = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

__version__: str

class InputError(ValueError):
    """Bad input; ``kind`` names the error, its fields are attributes (all in ``fields``)."""
    kind: str
    fields: Dict[str, Any]

class SolveError(RuntimeError):
    """A valid bed without a steady profile, or a failed fit; ``kind`` is the typed outcome
    (``reaches_packing``, ``no_free_surface``, ``collapse``, ``flux_underflow``,
    ``unresolved``, …), its fields are attributes (all in ``fields``)."""
    kind: str
    fields: Dict[str, Any]

class Coefficients:
    """f, df/dn*, P_c, κ, μ, n*μ at each state (arrays of the broadcast shape)."""
    @property
    def f(self) -> _F64: ...
    @property
    def dfdn(self) -> _F64: ...
    @property
    def pc(self) -> _F64: ...
    @property
    def kappa(self) -> _F64: ...
    @property
    def mu(self) -> Union[_F64, np.ma.MaskedArray]: ...
    @property
    def n_mu(self) -> _F64: ...
    def as_dict(self) -> Dict[str, Any]: ...
    def __iter__(self) -> Iterator[Any]: ...

class Closure:
    """A registered kinetic-theory closure, by name with its parameters."""
    def __init__(self, name: str, /, **parameters: Any) -> None: ...
    @staticmethod
    def from_json(text: str) -> "Closure": ...
    @property
    def name(self) -> str: ...
    @property
    def paper(self) -> str: ...
    @property
    def restitution(self) -> float: ...
    @property
    def pair_correlation(self) -> Optional[str]: ...
    @property
    def packing_density(self) -> float: ...
    @property
    def parameters(self) -> Dict[str, Any]: ...
    @property
    def validity(self) -> Dict[str, Any]: ...
    def with_restitution(self, restitution: float) -> "Closure": ...
    def with_parameter(self, parameter: str, value: Any) -> "Closure": ...
    def to_json(self) -> str: ...
    def evaluate(self, n: _ArrayLike, T: _ArrayLike) -> Coefficients: ...

def closures() -> List[Dict[str, Any]]:
    """The registered closures: name, paper, dense, parameters, required, validity."""

_Source = Union[_Path, Mapping[str, Any], "Scene"]

class Scene:
    """A bed to solve: closure, n_A*, drive, solver options."""
    def __init__(
        self,
        source: Optional[_Source] = None,
        *,
        closure: Optional[Union[Closure, str]] = None,
        area_density: Optional[float] = None,
        heat_input: Optional[float] = None,
        temperature: Optional[float] = None,
        tolerance: Optional[float] = None,
        method: Optional[str] = None,
        name: Optional[str] = None,
        sinks: Optional[Sequence[Dict[str, Any]]] = None,
    ) -> None: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def title(self) -> str: ...
    @property
    def closure(self) -> Closure: ...
    @property
    def area_density(self) -> float: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    def solve(self) -> "Profile": ...

class Profile:
    """A steady profile: mesh arrays, dense output, summary."""
    @property
    def z(self) -> _F64: ...
    @property
    def n(self) -> _F64: ...
    @property
    def T(self) -> _F64: ...
    @property
    def p(self) -> _F64: ...
    @property
    def q(self) -> _F64: ...
    @property
    def column_mass(self) -> _F64: ...
    def at(self, z: _ArrayLike) -> Dict[str, _F64]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def stats(self) -> Dict[str, Any]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def closure(self) -> Closure: ...
    @property
    def area_density(self) -> float: ...
    @property
    def heat_input(self) -> float: ...
    def height_of_mass_fraction(self, fraction: float) -> float: ...
    def __len__(self) -> int: ...

def solve(
    source: Optional[Union[_Source, Closure]] = None,
    *,
    closure: Optional[Union[Closure, str]] = None,
    area_density: Optional[float] = None,
    heat_input: Optional[float] = None,
    temperature: Optional[float] = None,
    tolerance: Optional[float] = None,
    method: Optional[str] = None,
    name: Optional[str] = None,
    sinks: Optional[Sequence[Dict[str, Any]]] = None,
) -> Profile: ...

def solve_floor(
    closure: Union[Closure, str],
    *,
    area_density: float,
    floor: Dict[str, Any],
    sinks: Optional[Sequence[Dict[str, Any]]] = None,
    tolerance: Optional[float] = None,
) -> Profile: ...

class Dataset:
    """One measured profile for a fit."""
    def __init__(
        self,
        name: str,
        *,
        z: _ArrayLike,
        n: _ArrayLike,
        area_density: float,
        heat_input: float,
        T: Optional[_ArrayLike] = None,
        T_z: Optional[_ArrayLike] = None,
        T_x: Optional[_ArrayLike] = None,
        n_err: Optional[_ArrayLike] = None,
        T_err: Optional[_ArrayLike] = None,
        T_z_err: Optional[_ArrayLike] = None,
        T_x_err: Optional[_ArrayLike] = None,
        floor: float = 0.0,
        normalize: bool = False,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def z(self) -> _F64: ...
    @property
    def n(self) -> _F64: ...
    @property
    def T(self) -> _F64: ...

class FitResult:
    """A fitted study for one closure."""
    @property
    def closure(self) -> str: ...
    @property
    def fitted_closure(self) -> Closure: ...
    @property
    def names(self) -> List[str]: ...
    @property
    def free(self) -> List[str]: ...
    @property
    def parameters(self) -> Dict[str, float]: ...
    @property
    def stderr(self) -> Dict[str, Optional[float]]: ...
    @property
    def intervals(self) -> Dict[str, Tuple[float, float]]: ...
    @property
    def at_bound(self) -> List[str]: ...
    @property
    def covariance(self) -> _F64: ...
    @property
    def correlation(self) -> _F64: ...
    @property
    def chi2(self) -> float: ...
    @property
    def reduced_chi2(self) -> Optional[float]: ...
    @property
    def dof(self) -> int: ...
    @property
    def aic(self) -> float: ...
    @property
    def bic(self) -> float: ...
    @property
    def p_value(self) -> Optional[float]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def termination(self) -> str: ...
    @property
    def weighted(self) -> bool: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def datasets(self) -> List[Dict[str, Any]]: ...
    @property
    def profiles(self) -> List[Profile]: ...
    @property
    def stats(self) -> Dict[str, Any]: ...

@overload
def fit(
    study: Optional[_Path] = None,
    *,
    datasets: Optional[Sequence[Dataset]] = None,
    closure: Optional[Union[Closure, str]] = None,
    closures: None = None,
    fit_restitution: bool = True,
    tolerance: Optional[float] = None,
    profile_intervals: Optional[float] = None,
    sinks: Optional[Sequence[Dict[str, Any]]] = None,
) -> FitResult: ...
@overload
def fit(
    study: Optional[_Path] = None,
    *,
    datasets: Optional[Sequence[Dataset]] = None,
    closure: Optional[Union[Closure, str]] = None,
    closures: Sequence[str],
    fit_restitution: bool = True,
    tolerance: Optional[float] = None,
    profile_intervals: Optional[float] = None,
    sinks: Optional[Sequence[Dict[str, Any]]] = None,
) -> List[FitResult]: ...

def synth(
    source: Optional[Union[Profile, _Source, Closure]] = None,
    *,
    heights: _ArrayLike,
    noise: float,
    seed: int = 1,
    floor: float = 0.0,
    closure: Optional[Union[Closure, str]] = None,
    area_density: Optional[float] = None,
    heat_input: Optional[float] = None,
    temperature: Optional[float] = None,
    tolerance: Optional[float] = None,
) -> Dict[str, Optional[_F64]]: ...

class Sweep:
    """A parameter study: base scene, closures, axes."""
    def __init__(
        self,
        source: Optional[_Path] = None,
        *,
        scene: Optional[_Source] = None,
        axes: Optional[Mapping[str, Any]] = None,
        closures: Optional[Sequence[str]] = None,
        sample: Optional[Mapping[str, int]] = None,
        name: Optional[str] = None,
    ) -> None: ...
    def __len__(self) -> int: ...
    @property
    def columns(self) -> List[str]: ...
    @property
    def units(self) -> Dict[str, str]: ...
    @property
    def csv_header(self) -> str: ...
    @property
    def base(self) -> Dict[str, Any]: ...
    def run(self, beds: Optional[Sequence[int]] = None, threads: Optional[int] = None) -> SweepResult: ...

def _from_state(kind: str, state: str) -> Any: ...
def _coefficients(*arrays: Any) -> Coefficients: ...
def _evaluate_seconds(closure: Closure, n: npt.NDArray[np.float64], T: npt.NDArray[np.float64]) -> float:
    """Benchmark hook: seconds of the Rust loop of `Closure.evaluate` on these arrays."""

def _profiles_svg(profiles: List[Profile], title: str, labels: Optional[List[str]] = None,
                  z_max: Optional[float] = None, size: Optional[str] = None) -> str: ...
def _fit_svg(results: List[FitResult], size: Optional[str] = None) -> str: ...
def _report(path: str) -> List[Tuple[str, bytes]]: ...
