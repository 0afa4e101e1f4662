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
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np

from . import Sweep, SweepResult

__all__ = ["split", "run_chunk", "sweep"]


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
