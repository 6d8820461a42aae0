"""Sweeps on a cluster: a Dask client as a ``concurrent.futures.Executor``.

:func:`rotor_twin.integrate.sweep.bifurcation_sweep` runs its branches on any executor; this
module makes one from a Dask scheduler (Dask does the scheduling, retries and data movement:
no home-made distributed engine). The workers must have rotor-twin installed (the same
version): they import :func:`~rotor_twin.integrate.sweep.run_branch` and rebuild the model
from its class (pickled by reference) and params.

Dask is the optional extra ``rotor-twin[cluster]`` (pinned with the rest in constraints.txt).
"""
from __future__ import annotations

import contextlib
from collections.abc import Iterator
from concurrent.futures import Executor

from rotor_twin.integrate.errors import SweepError

__all__ = ["dask_executor"]


@contextlib.contextmanager
def dask_executor(address: str, n_workers: int | None = None) -> Iterator[Executor]:
    """An executor on the Dask scheduler at ``address`` (closed on exit).

    ``address``: ``tcp://host:8786`` (a running ``dask scheduler``), or ``local`` for a
    cluster of ``n_workers`` single-threaded worker processes on this machine, listening on
    127.0.0.1 only (for trying a cluster run out, and for the tests).
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SweepError("--dask needs Dask: pip install 'rotor-twin[cluster]' "
                         "(dask and distributed, pinned in constraints.txt)") from None
    with contextlib.ExitStack() as stack:
        if address == "local":
            if n_workers is not None and n_workers < 1:
                raise SweepError(f"n_workers: must be >= 1 (got {n_workers})")
            cluster = stack.enter_context(LocalCluster(
                n_workers=n_workers or 2, threads_per_worker=1, processes=True,
                host="127.0.0.1", dashboard_address=None, silence_logs=40))
            client = stack.enter_context(Client(cluster))
        else:
            if "://" not in address:
                raise SweepError(f"--dask: {address!r} is not a scheduler address "
                                 "(tcp://host:port) or 'local'")
            try:
                client = stack.enter_context(Client(address, timeout=30))
            except OSError as e:
                raise SweepError(f"--dask: cannot reach the scheduler at {address}: {e}") from None
        yield client.get_executor(pure=False)
