"""Alarm flags with hysteresis and minimum dwell time, so a flag does not flap on noise.

A flag turns ON when the value has stayed at or beyond ``on_threshold`` for at least
``min_dwell`` seconds, and OFF when it has stayed at or within ``off_threshold`` for
``min_dwell`` seconds (the classic two-level alarm with a delay timer, as in ISA-18.2
alarm management). Values between the two thresholds keep the current state and cancel
a pending change. The flag is driven by (t, value) pairs only, never by the wall clock, so a
live node, a replayed bag and a direct call give the same transitions for the same data.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._results import ResultMixin
from .errors import AnalysisInputError, require

__all__ = ["Flag", "FlagTransition", "FlagUpdate"]


@dataclass(frozen=True)
class FlagTransition(ResultMixin):
    """A change of state: when it was committed, to what, and since when the value qualified."""

    t: float          #: time the dwell was satisfied (the transition time)
    state: bool       #: new state
    value: float      #: value at t
    since: float      #: time the value first qualified (t - since >= min_dwell)


@dataclass(frozen=True)
class FlagUpdate(ResultMixin):
    """Result of one :meth:`Flag.update`."""

    t: float
    value: float
    state: bool                       #: state after this update
    changed: bool                     #: True if this update committed a transition
    pending_since: float | None       #: start of a pending (not yet committed) change
    transition: FlagTransition | None


class Flag:
    """Two-threshold flag with a minimum dwell time.

    Parameters
    ----------
    on_threshold, off_threshold : with ``direction='above'`` (default) the flag is raised by
        values >= on_threshold and cleared by values <= off_threshold (requires
        off_threshold <= on_threshold); with ``direction='below'`` the inequalities flip (a
        low-margin alarm). The gap is the hysteresis: make it a few noise standard
        deviations of the monitored value.
    min_dwell : seconds the value must qualify, continuously, before the state changes
        (0 = immediately). Use a few analysis-window periods.
    initial : starting state. ``name`` is carried into ``to_dict``.
    max_history : transitions kept in :attr:`transitions` (oldest dropped): memory is flat.

    ``update(t, value)`` must be called with non-decreasing t. A NaN value (no evidence)
    keeps the state and cancels any pending change.
    """

    def __init__(self, on_threshold: float, off_threshold: float, min_dwell: float = 0.0, *,
                 direction: str = "above", initial: bool = False, name: str = "",
                 max_history: int = 1000) -> None:
        require(direction in ("above", "below"),
                f"direction={direction!r} must be 'above' or 'below'")
        on, off = float(on_threshold), float(off_threshold)
        require(np.isfinite(on) and np.isfinite(off),
                "on_threshold and off_threshold must be finite")
        if direction == "above":
            require(off <= on,
                    f"off_threshold={off} must be <= on_threshold={on} for direction='above'")
        else:
            require(off >= on,
                    f"off_threshold={off} must be >= on_threshold={on} for direction='below'")
        require(np.isfinite(min_dwell) and min_dwell >= 0, f"min_dwell={min_dwell} must be >= 0 s")
        require(int(max_history) >= 1, f"max_history={max_history} must be >= 1")
        self.on_threshold, self.off_threshold = on, off
        self.min_dwell = float(min_dwell)
        self.direction = direction
        self.name = str(name)
        self.max_history = int(max_history)
        self._initial = bool(initial)
        self.reset()

    def reset(self) -> None:
        """Back to the initial state, no history (e.g. when a replay restarts)."""
        self.state = self._initial
        self._pending: float | None = None
        self._last_t: float | None = None
        self.transitions: list[FlagTransition] = []

    def _qualifies_on(self, v: float) -> bool:
        return v >= self.on_threshold if self.direction == "above" else v <= self.on_threshold

    def _qualifies_off(self, v: float) -> bool:
        return v <= self.off_threshold if self.direction == "above" else v >= self.off_threshold

    def update(self, t: float, value: float) -> FlagUpdate:
        """Feed one (t, value) sample; returns the state and any committed transition."""
        t = float(t)
        v = float(value)
        if not np.isfinite(t):
            raise AnalysisInputError(f"t={t} must be finite")
        if self._last_t is not None and t < self._last_t:
            raise AnalysisInputError(f"t={t} is before the previous update t={self._last_t}; "
                                     "call reset() when a replay restarts")
        self._last_t = t
        trans = None
        if np.isnan(v):
            self._pending = None
        else:
            wants_change = self._qualifies_off(v) if self.state else self._qualifies_on(v)
            if not wants_change:
                self._pending = None
            else:
                if self._pending is None:
                    self._pending = t
                if t - self._pending >= self.min_dwell:
                    self.state = not self.state
                    trans = FlagTransition(t=t, state=self.state, value=v, since=self._pending)
                    self.transitions.append(trans)
                    if len(self.transitions) > self.max_history:
                        del self.transitions[0]
                    self._pending = None
        return FlagUpdate(t=t, value=v, state=self.state, changed=trans is not None,
                          pending_since=self._pending, transition=trans)

    def update_many(self, t: Sequence[float], values: Sequence[float]) -> np.ndarray:
        """Feed a series; returns the state after each sample (bool array)."""
        ta = np.asarray(t, dtype=float)
        va = np.asarray(values, dtype=float)
        require(ta.shape == va.shape and ta.ndim == 1, "t and values must be 1-D of equal length")
        return np.array([self.update(ti, vi).state for ti, vi in zip(ta, va)], dtype=bool)

    def to_dict(self) -> dict:
        """Configuration, state and transition history as JSON-safe values."""
        return {"name": self.name, "state": bool(self.state), "on_threshold": self.on_threshold,
                "off_threshold": self.off_threshold, "min_dwell": self.min_dwell,
                "direction": self.direction, "pending_since": self._pending,
                "transitions": [tr.to_dict() for tr in self.transitions]}

    def __repr__(self) -> str:
        return (f"Flag(name={self.name!r}, state={self.state}, on={self.on_threshold}, "
                f"off={self.off_threshold}, min_dwell={self.min_dwell}, "
                f"direction={self.direction!r})")
