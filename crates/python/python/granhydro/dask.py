"""Sweeps and solves over a ``dask.distributed`` cluster.

The pattern: a :class:`granhydro.Sweep` pickles (its keys and its base scene travel, not a
file path), so each task gets the sweep and a chunk of bed indices, runs the chunk on its
worker's threads with the GIL released, and sends back a :class:`granhydro.SweepResult`
(plain arrays); the chunks are joined in bed order. A bed's row depends on that bed alone, so
the joined result equals the serial one exactly, whatever the chunking and the cluster::

    from dask.distributed import Client, LocalCluster
    import granhydro, granhydro.dask

    sweep = granhydro.Sweep("examples/sweeps/restitution-heat.toml")
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        result = granhydro.dask.sweep(client, sweep, chunks=8)
    assert result == sweep.run()

Solves map the same way: ``client.map(granhydro.solve, scenes)`` (scenes and profiles pickle).
Simulations too: :func:`simulate` runs every spec at every seed, one task each, and returns
the results in order, each equal to ``granhydro.simulate(spec, seed=k)`` on one machine;
``granhydro.combine`` pools the runs of one bed.
"""

from __future__ import annotations

from typing import Any, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import InputError, Sweep, SweepResult
from .simulation import SimulationResult
from .simulation import simulate as _simulate_here

__all__ = ["split", "run_chunk", "simulate", "sweep"]


def split(count: int, parts: int) -> List[List[int]]:
    """Bed indices 0..count-1 cut into ``parts`` strided chunks (bed k in chunk k mod parts,
    as ``granhydro sweep --shard``: neighbours, of similar cost, go to different chunks)."""
    if parts < 1:
        raise ValueError(f"chunks must be >= 1, got {parts}")
    return [list(range(i, count, parts)) for i in range(min(parts, max(count, 1)))]


def run_chunk(sweep: Sweep, beds: Sequence[int], threads: Optional[int] = None) -> SweepResult:
    """Runs one chunk of a sweep (the task each worker runs)."""
    return sweep.run(beds, threads)


def sweep(client: Any, sweep: Sweep, chunks: Optional[int] = None,
          threads: Optional[int] = 1) -> SweepResult:
    """Runs ``sweep`` over the workers of a ``dask.distributed`` ``client``: the beds cut into
    ``chunks`` strided chunks (default four per worker thread), each a task running on
    ``threads`` threads (default 1: the cluster's threads are the parallelism), joined in bed
    order. Equal to ``sweep.run()``."""
    if chunks is None:
        chunks = 4 * max(1, sum(client.nthreads().values()))
    parts = split(len(sweep), chunks)
    remote = client.scatter(sweep, broadcast=True)
    futures = [client.submit(run_chunk, remote, beds, threads, pure=False) for beds in parts]
    return SweepResult.concat(client.gather(futures))


def simulate(client: Any, specs: Union[Any, Sequence[Any]], seeds: Optional[Sequence[int]] = None,
             **overrides: Any) -> List[SimulationResult]:
    """Runs the simulation of every spec in ``specs`` (paths or dicts, as
    :func:`granhydro.simulate` takes; one spec alone is a list of one) at every seed in
    ``seeds`` (default: each spec's own), one task per run over the workers of a
    ``dask.distributed`` ``client``, with ``overrides`` applied to each. The results come back
    in order (spec-major), each the same, bit for bit, as the run on one machine; pool the runs
    of one spec with :func:`granhydro.combine`. A path must be readable on the workers: give a
    dict (``granhydro.examples.simulation(name)``) for a remote cluster."""
    for key in ("seed", "checkpoint"):
        if key in overrides:
            raise InputError(f"granhydro.dask.simulate: {key}= belongs to one run; give the "
                             f"seeds as seeds=[...] (every task keeps no checkpoint)")
    if isinstance(specs, (str, Mapping)) or hasattr(specs, "__fspath__"):
        specs = [specs]
    seeds = [None] if seeds is None else list(seeds)
    runs = [(spec, seed) for spec in specs for seed in seeds]
    futures = [client.submit(_simulate_here, spec, seed=seed, pure=False, **overrides)
               for spec, seed in runs]
    return client.gather(futures)
