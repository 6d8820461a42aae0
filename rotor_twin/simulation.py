"""Drive a model through a scenario: speed profile, output blocks, keyphasor events, pacing-free.

This is the simulator without ROS: the simulator node publishes what :class:`Simulation` yields,
and ``rotor-twin simulate`` writes it straight into a bag. Simulation time starts at 0 at the
first output sample; the scenario's ``settle_time`` is integrated before that (t < 0) and not
output, so a published run starts on the attractor.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rotor_twin.config import Scenario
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
        i = np.nonzero(drev)[0]
        frac = (2 * np.pi * rev[i + 1] - aa[i]) / (aa[i + 1] - aa[i])
        return tt[i] + frac * (tt[i + 1] - tt[i])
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
                from rotor_twin.errors import ConfigError

                raise ConfigError(f"simulation.initial_state: needs {n0} values "
                                  f"(got {self.state.shape[0]})")
        else:
            self.state = self.model.initial_state().astype(float)
        self.t = -sim.settle_time
        self._angle_idx = [(s.name, self.model.channel_index(s.angle_channel))
                           for s in self.model.shafts if s.events]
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
            for name, j in self._angle_idx:
                events += [(name, float(te)) for te in keyphasor_events(t_prev, y_prev[j], t, y[:, j])]
            events.sort(key=lambda e: e[1])
        self._last = (float(t[-1]), y[-1].copy())
        self.samples_out += len(t)
        return SimBlock(t=t, y=y, events=events, speed=self.speed_at(self.t))

    def blocks(self, duration: float):
        """Yield blocks until ``duration`` seconds of simulation time are output."""
        total = int(round(duration * self.fs))
        done = 0
        while done < total:
            n = min(self.block_samples, total - done)
            yield self.next_block(n)
            done += n

    def model_lyapunov(self, duration: float) -> float:
        """Benettin exponent [1/s] from a copy of the current state (the twin's ground truth)."""
        return float(self.model.lyapunov(self.state.copy(), self.t, duration, self.speed_at(self.t)))
