"""Bounded ring buffer of multi-channel sample blocks for online analysis (flat memory).

The buffer is one preallocated (capacity, n_channels) array plus a time column; appending
overwrites the oldest rows, reading returns a time-ordered copy. A live node appends each
incoming block and analyses ``last_seconds(T)``; replaying a bag through the same buffer
gives the same windows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._checks import _finite_and_increasing
from ._results import ResultMixin
from .errors import AnalysisInputError, require

__all__ = ["RingBuffer", "WindowData"]


@dataclass(frozen=True)
class WindowData(ResultMixin):
    """A time-ordered copy of the newest samples."""

    t: np.ndarray                 #: (n,) sample times (s)
    data: np.ndarray              #: (n, n_channels)
    channels: tuple[str, ...]     #: channel names

    def channel(self, name: str) -> np.ndarray:
        """Column of one named channel."""
        try:
            return self.data[:, self.channels.index(name)]
        except ValueError:
            raise AnalysisInputError(f"channel {name!r} not in {self.channels}") from None

    @property
    def duration(self) -> float:
        """t[-1] - t[0] (0 for fewer than 2 samples)."""
        return float(self.t[-1] - self.t[0]) if self.t.size >= 2 else 0.0


class RingBuffer:
    """Fixed-capacity buffer of timed multi-channel samples.

    Parameters
    ----------
    capacity : rows kept (choose >= window length x sample rate; memory is
        capacity x (n_channels + 1) x 8 bytes, allocated once).
    channels : number of channels, or their names.
    """

    def __init__(self, capacity: int, channels: int | Sequence[str] = 1) -> None:
        require(int(capacity) == capacity and capacity >= 1,
                f"capacity={capacity} must be an integer >= 1")
        if isinstance(channels, (int, np.integer)):
            require(channels >= 1, f"channels={channels} must be >= 1")
            names = tuple(f"ch{i}" for i in range(int(channels)))
        else:
            names = tuple(str(c) for c in channels)
            require(len(names) >= 1 and len(set(names)) == len(names),
                    f"channels={channels!r} must be unique names")
        self.capacity = int(capacity)
        self.channels = names
        self._t = np.zeros(self.capacity)
        self._x = np.zeros((self.capacity, len(names)))
        self._head = 0          # next row to write
        self._size = 0

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return len(self.channels)

    def __len__(self) -> int:
        return self._size

    def clear(self) -> None:
        """Drop all samples (the storage is kept)."""
        self._head = 0
        self._size = 0

    @property
    def last_time(self) -> float | None:
        """Time of the newest sample (None if empty)."""
        return None if self._size == 0 else float(self._t[(self._head - 1) % self.capacity])

    def append(self, t: Sequence[float] | np.ndarray | float, block) -> None:
        """Append samples: ``t`` (m,) strictly increasing and after the newest sample,
        ``block`` (m, n_channels) (or (m,) for one channel, or (n_channels,) for m = 1).
        A block longer than the capacity keeps its newest rows."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        xa = np.asarray(block, dtype=float)
        if xa.ndim == 1:
            xa = xa[:, None] if self.n_channels == 1 else xa[None, :]
        if not (ta.ndim == 1 and xa.ndim == 2 and xa.shape == (ta.size, self.n_channels)):
            raise AnalysisInputError(f"block must be ({ta.size}, {self.n_channels}) for "
                                     f"{ta.size} times, got {xa.shape}")
        if ta.size == 0:
            return
        finite, increasing = _finite_and_increasing(ta)
        require(finite, "t contains NaN or inf")
        require(increasing, "t must be strictly increasing within a block")
        last = self.last_time
        if last is not None and ta[0] <= last:
            raise AnalysisInputError(f"block starts at t={ta[0]} <= newest sample t={last}; "
                                     "call clear() when a replay restarts")
        if ta.size > self.capacity:
            ta, xa = ta[-self.capacity:], xa[-self.capacity:]
        m = ta.size
        # rows head .. head+m-1 (mod capacity): at most two contiguous slices
        first = min(m, self.capacity - self._head)
        self._t[self._head:self._head + first] = ta[:first]
        self._x[self._head:self._head + first] = xa[:first]
        if first < m:
            self._t[:m - first] = ta[first:]
            self._x[:m - first] = xa[first:]
        self._head = int((self._head + m) % self.capacity)
        self._size = min(self._size + m, self.capacity)

    def last(self, n: int | None = None) -> WindowData:
        """The newest ``n`` samples (all if None), oldest first, as a copy."""
        n = self._size if n is None else int(n)
        require(n >= 0, f"n={n} must be >= 0")
        n = min(n, self._size)
        start = (self._head - n) % self.capacity
        if start + n <= self.capacity:       # one contiguous run
            t = self._t[start:start + n].copy()
            x = self._x[start:start + n].copy()
        else:                                # wrapped: tail of the storage, then its head
            t = np.concatenate((self._t[start:], self._t[:start + n - self.capacity]))
            x = np.concatenate((self._x[start:], self._x[:start + n - self.capacity]))
        return WindowData(t=t, data=x, channels=self.channels)


    def last_seconds(self, duration: float) -> WindowData:
        """Samples with t >= newest - duration, oldest first (a copy)."""
        require(duration >= 0 and np.isfinite(duration), f"duration={duration} must be >= 0 s")
        w = self.last()
        if w.t.size == 0:
            return w
        k = int(np.searchsorted(w.t, w.t[-1] - duration, side="left"))
        return WindowData(t=w.t[k:], data=w.data[k:], channels=self.channels)
