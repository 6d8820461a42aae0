"""Drive a model through a scenario: speed profile, output blocks, keyphasor events, pacing-free.

This is the simulator without ROS: the simulator node publishes what :class:`Simulation` yields,
and ``rotor-twin simulate`` writes it straight into a bag. Simulation time starts at 0 at the
first output sample; the scenario's ``settle_time`` is integrated before that (t < 0) and not
output, so a published run starts on the attractor.
"""
from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from rotor_twin.config import Scenario
from rotor_twin.errors import ConfigError
from rotor_twin.models.base import DivergenceError, DrivetrainModel


@dataclass
class SimBlock:
    """One output block: samples, keyphasor events ``(shaft, t_event)``, the speed at its end."""

    t: np.ndarray
    y: np.ndarray
    events: list[tuple[str, float]] = field(default_factory=list)
    speed: float = 0.0


def keyphasor_events(t_prev: float, a_prev: float, t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Times where the unwrapped angle ``a`` passes a multiple of 2π (linear interpolation).

    ``(t_prev, a_prev)`` is the last sample of the previous block, so events at block seams are
    neither lost nor doubled.
    """
    tt = np.concatenate(([t_prev], t))
    aa = np.concatenate(([a_prev], a))
    rev = np.floor(aa / (2 * np.pi))
    drev = np.diff(rev)
    if np.all((drev == 0.0) | (drev == 1.0)):  # forward, at most one pulse per sample: vectorised
        at = np.nonzero(drev)[0]
        frac = (2 * np.pi * rev[at + 1] - aa[at]) / (aa[at + 1] - aa[at])
        return tt[at] + frac * (tt[at + 1] - tt[at])
    idx = np.nonzero(drev != 0)[0]
    out = []
    for i in idx:  # reverse rotation or several pulses within one sample: rare
        lo, hi = rev[i], rev[i + 1]
        step = 1.0 if hi > lo else -1.0
        k = lo + (1.0 if step > 0 else 0.0)
        while (k <= hi) if step > 0 else (k > hi):
            target = 2 * np.pi * k
            frac = (target - aa[i]) / (aa[i + 1] - aa[i])
            out.append(tt[i] + frac * (tt[i + 1] - tt[i]))
            k += step
    return np.asarray(out)


@njit(cache=True)
def _simple_events(t_prev, a_prev, t, A, times, which):  # pragma: no cover - compiled
    """Forward passes of multiples of 2π, at most one per sample, column by column.

    Fills ``times``/``which`` (column-major order) with the expression of
    :func:`keyphasor_events`; returns the count, -1 if a column turns backwards or passes
    several multiples within a sample (the caller takes the general path), -2 if the output
    arrays are full.
    """
    n, k = A.shape
    two_pi = 2 * np.pi
    count = 0
    for j in range(k):
        a0 = a_prev[j]
        t0 = t_prev
        r0 = np.floor(a0 / two_pi)
        for i in range(n):
            a1 = A[i, j]
            r1 = np.floor(a1 / two_pi)
            d = r1 - r0
            if d != 0.0:
                if d != 1.0:
                    return -1
                if count == times.size:
                    return -2
                frac = (two_pi * r1 - a0) / (a1 - a0)
                times[count] = t0 + frac * (t[i] - t0)
                which[count] = j
                count += 1
            a0, t0, r0 = a1, t[i], r1
    return count


def keyphasor_events_all(t_prev: float, a_prev: np.ndarray, t: np.ndarray, A: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`keyphasor_events` of every column of ``A`` (n, k) at once, in time order.

    Returns ``(times, column)``: the event times, ascending (ties in column order), and the
    column of each. The same numbers as :func:`keyphasor_events` column by column (the same
    expression, compiled); when a column turns backwards or passes several multiples of 2π
    within one sample, the whole block takes that function's general path column by column.
    """
    A = np.ascontiguousarray(A, dtype=float)
    a_prev = np.ascontiguousarray(a_prev, dtype=float)
    t = np.ascontiguousarray(t, dtype=float)
    cap = 4 * A.shape[1] + 64
    while True:
        times = np.empty(cap)
        which = np.empty(cap, dtype=np.int64)
        count = _simple_events(float(t_prev), a_prev, t, A, times, which)
        if count != -2:
            break
        cap = min(4 * cap, A.size)  # full: more room (at most one event per sample here)
    if count >= 0:
        times, which = times[:count], which[:count]
    else:
        parts = [keyphasor_events(t_prev, float(a_prev[j]), t, A[:, j]) for j in range(A.shape[1])]
        times = np.concatenate(parts)
        which = np.concatenate([np.full(p.size, j, dtype=np.int64) for j, p in enumerate(parts)])
    order = np.lexsort((which, times))
    return times[order], which[order]


class Simulation:
    """Advance a scenario's model block by block (see the module docstring)."""

    def __init__(self, scenario: Scenario, model: DrivetrainModel | None = None) -> None:
        self.scenario = scenario
        self.model = model if model is not None else scenario.make_model()
        sim = scenario.simulation
        self.fs = sim.sample_rate
        self.dt = 1.0 / self.fs
        self.block_samples = max(1, int(round(sim.block_duration * self.fs)))
        if sim.initial_state is not None:
            self.state = np.asarray(sim.initial_state, dtype=float)
            n0 = self.model.initial_state().shape[0]
            if self.state.shape != (n0,):
                raise ConfigError(f"simulation.initial_state: needs {n0} values "
                                  f"(got {self.state.shape[0]})")
        else:
            self.state = self.model.initial_state().astype(float)
        self.t = -sim.settle_time
        keyed = [s for s in self.model.shafts if s.events]  # shafts with a keyphasor
        self._angle_names = [s.name for s in keyed]
        self._angle_cols = np.array([self.model.channel_index(s.angle_channel) for s in keyed],
                                    dtype=np.int64)
        self._last: tuple[float, np.ndarray] | None = None
        self.samples_out = 0

    def speed_at(self, t: float) -> float:
        """The driven speed at simulation time ``t``."""
        return self.scenario.speed.at(max(t, 0.0), self.model.nominal_speed)

    def _corners(self, t0: float, n: int) -> list[int]:
        """Sample counts at which a ramp corner falls inside the next ``n`` samples."""
        sp = self.scenario.speed
        if sp.profile != "ramp":
            return []
        out = []
        for tc in (max(sp.t_start, 0.0), sp.t_end):
            k = int(np.ceil((tc - t0) / self.dt - 1e-9))
            if 0 < k < n:
                out.append(k)
        return sorted(set(out))

    def _advance(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        # the model ramps the speed linearly over a call: split calls at the profile's corners
        ts, ys, done = [], [], 0
        for k in self._corners(self.t, n) + [n]:
            m = k - done
            s0 = self.speed_at(self.t)
            s1 = self.speed_at(self.t + m * self.dt)
            blk = self.model.advance(self.state, self.t, m, self.dt, s0, s1)
            if not np.isfinite(blk.y).all():  # models must raise; never let NaN through
                raise DivergenceError(self.model.name, self.t, "non-finite output")
            self.t = float(self.t + m * self.dt)
            ts.append(blk.t)
            ys.append(blk.y)
            done = k
        if len(ts) == 1:
            return ts[0], ys[0]
        return np.concatenate(ts), np.concatenate(ys)

    def settle(self) -> None:
        """Integrate the settle time (t < 0) without output."""
        while self.t < -0.5 * self.dt:
            n = min(self.block_samples * 20, int(round(-self.t * self.fs)))
            if n <= 0:
                break
            t, y = self._advance(n)
            self._last = (float(t[-1]), y[-1].copy())
        self.t = 0.0

    def next_block(self, n: int | None = None) -> SimBlock:
        """The next output block (``n`` samples, default the scenario's block size)."""
        if self.t < -0.5 * self.dt:
            self.settle()
        t, y = self._advance(self.block_samples if n is None else n)
        events: list[tuple[str, float]] = []
        if self._last is not None:
            t_prev, y_prev = self._last
            if self._angle_names:
                cols = self._angle_cols
                te, which = keyphasor_events_all(t_prev, y_prev[cols], t, y[:, cols])
                names = self._angle_names
                events = [(names[w], te_) for w, te_ in zip(which.tolist(), te.tolist())]
        self._last = (float(t[-1]), y[-1].copy())
        self.samples_out += len(t)
        return SimBlock(t=t, y=y, events=events, speed=self.speed_at(self.t))

    def blocks(self, duration: float) -> Generator[SimBlock, None, None]:
        """Yield blocks until ``duration`` seconds of simulation time are output."""
        total = int(round(duration * self.fs))
        done = 0
        while done < total:
            n = min(self.block_samples, total - done)
            yield self.next_block(n)
            done += n

    def model_lyapunov(self, duration: float) -> float:
        """Benettin exponent [1/s] from a copy of the current state (the twin's ground truth)."""
        return float(self.model.lyapunov(self.state.copy(), self.t, duration,
                                         self.speed_at(self.t)))
