"""Run an iterator one or two items ahead of its consumer, in a background thread.

``rotor-twin simulate`` spends about half of its time in a model's compiled block kernel and
half in Python (encoding the block's messages, writing them into the bag). The block kernels are
compiled with ``nogil=True``, so a thread that computes block k+1 while the main thread encodes
and writes block k runs on the second core. The items come out in the order the iterator made
them and are the same objects, so what is written does not change; only the wall time does.

The iterator must not share mutable state with the consumer: the simulation advances its own
state, and a :class:`~rotor_twin.simulation.SimBlock` is fresh arrays each time.
"""
from __future__ import annotations

import queue
import threading
from collections.abc import Generator, Iterable
from typing import TypeVar

T = TypeVar("T")

_DONE = object()


class _Raised:
    """An exception of the iterator, carried to the consumer."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


def ahead(items: Iterable[T], depth: int = 2, *,
          name: str = "rotor-twin-ahead") -> Generator[T, None, None]:
    """Yield ``items`` in order, computed up to ``depth`` items ahead in a background thread.

    An exception of the iterator is raised in the consumer at the item where it happened (the
    items before it are yielded first). When the consumer stops early (``break``, an exception,
    ``close()``), the thread is told to stop and is joined; it stops after the item in progress.
    """
    if depth < 1:
        raise ValueError(f"depth: must be >= 1 (got {depth})")
    q: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def put(x: object) -> bool:
        while not stop.is_set():
            try:
                q.put(x, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def run() -> None:
        try:
            for x in items:
                if not put(x):
                    return
        except BaseException as e:  # noqa: BLE001 - carried to the consumer, raised there
            put(_Raised(e))
            return
        put(_DONE)

    th = threading.Thread(target=run, name=name, daemon=True)
    th.start()
    try:
        while True:
            x = q.get()
            if x is _DONE:
                return
            if isinstance(x, _Raised):
                raise x.exc
            yield x
    finally:
        stop.set()
        th.join()
