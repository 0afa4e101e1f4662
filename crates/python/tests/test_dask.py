"""A sweep of 288 beds over a dask.distributed LocalCluster with two worker processes equals
the serial run exactly."""

import pytest

import granhydro as gh
import granhydro.dask as ghd
from conftest import REPO

distributed = pytest.importorskip("distributed")


def test_local_cluster_sweep_equals_serial():
    scene = gh.Scene(REPO / "examples" / "n60g15.toml")
    s = gh.Sweep(scene=scene, axes={"heat_input": {"log": [0.2, 50.0], "points": 24},
                                     "layers": {"linear": [0.5, 8.0], "points": 6}},
                 closures=["garzo-dufty", "lun"])
    assert len(s) == 288
    serial = s.run(threads=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert len(client.nthreads()) == 2
        result = ghd.sweep(client, s, chunks=8)
        pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert len(pids) == 2
    assert result == serial
    for key in serial.keys:
        a, b = serial[key], result[key]
        assert type(a) is type(b), key
        assert (a == b).all() if a.dtype == object else \
            (a.tolist() == b.tolist()), key
