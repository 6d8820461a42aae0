"""Bifurcation sweeps: stroboscopic Poincaré points, amplitudes and regimes against a parameter.

A sweep steps a parameter through ``values`` and, at each step, lets the model settle, records a
window and keeps (a) the stroboscopic Poincaré points of the chosen channels (one per forcing
period), (b) the amplitude of the first channel, (c) the detected regime (period-n, or
quasi-periodic / chaotic, optionally separated by the model's Lyapunov exponent). Within one
direction the final state of a step is the initial state of the next (numerical continuation),
so coexisting attractors and jumps show up as different forward and backward branches.

Generic over any model that offers the small protocol :class:`SweepModel` (every
:class:`rotor_twin.models.base.DrivetrainModel` does; this module imports no model):

* the swept parameter is the speed (``param=None`` or the model's ``speed_parameter``: the
  speed is passed to ``advance``), or any field of the params dataclass (the model is rebuilt
  with ``dataclasses.replace`` and run at its ``nominal_speed``);
* the stroboscopic period is ``model.strobe_period(speed)`` (one revolution of the driven
  shaft, or e.g. the mesh period of ``gear_pair``); before recording, the run is advanced to
  the next multiple of 2π of the first shaft's angle channel, so the section sits at a fixed
  keyphasor phase;
* the channels default to ``model.strobe_channels`` when not empty, else the first channel.

Parallelism: the work is split into *branches* (each direction, optionally cut into contiguous
chunks that start from the model's initial state with an extra warm-up) and the branches run in
a :class:`concurrent.futures.ProcessPoolExecutor` (spawn context), or in any
``concurrent.futures.Executor`` passed as ``executor``. Workers receive only the model class
(pickled by reference), its params dataclass and plain settings and rebuild the model (numba
functions are not pickled; each worker loads or compiles the kernels once). On a cluster the
branches go to Dask (:func:`rotor_twin.integrate.cluster.dask_executor`, ``rotor-twin sweep --dask
ADDRESS``)::

    from rotor_twin.integrate.cluster import dask_executor
    with dask_executor("tcp://scheduler:8786") as ex:
        result = bifurcation_sweep(GearPair, values, "omega_i", chunks=16, executor=ex)

(no home-made distributed engine here: Dask does scheduling, retries and data movement).
"""
from __future__ import annotations

import csv
import dataclasses
import math
import multiprocessing
import os
import queue as queue_mod
import sys
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, ProcessPoolExecutor, as_completed, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Protocol

import numpy as np
from tqdm.auto import tqdm

from rotor_twin.integrate.errors import DivergenceError, SweepError

DIRECTIONS = ("forward", "backward")


class _ChannelLike(Protocol):
    name: str


class _ShaftLike(Protocol):
    angle_channel: str
    speed_channel: str


class _BlockLike(Protocol):
    y: np.ndarray


class SweepModel(Protocol):
    """What a sweep needs of a model (a subset of ``rotor_twin.models.base.DrivetrainModel``)."""

    name: ClassVar[str]
    speed_parameter: ClassVar[str]
    strobe_channels: ClassVar[tuple[str, ...]]
    params: Any

    def __init__(self, params: Any) -> None: ...

    @property
    def channels(self) -> tuple[_ChannelLike, ...]: ...

    @property
    def shafts(self) -> tuple[_ShaftLike, ...]: ...

    @property
    def nominal_speed(self) -> float: ...

    def channel_index(self, name: str) -> int: ...

    def initial_state(self) -> np.ndarray: ...

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> _BlockLike: ...

    def strobe_period(self, speed: float) -> float: ...

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float: ...
_MAX_BLOCK = 200_000  # samples per advance() call while settling (bounds the memory)


@dataclass(frozen=True)
class SweepSettings:
    """Knobs of a sweep step (all counts in stroboscopic periods of the forcing/keyphasor).

    * ``settle_periods``: discarded before recording at each step. Continuation carries the
      state, so this only has to cover the transient caused by the parameter increment; for the
      first step of a branch ``warmup_periods`` is used instead (paper 002 discards 1000).
    * ``record_periods``: recorded periods = number of Poincaré points per step; must be at
      least ``2 n_max`` so a period-n orbit repeats twice.
    * ``samples_per_period``: output samples per period (the amplitude is taken over them).
    * ``channels``: channels whose Poincaré points are kept; the first also gives the amplitude.
    * ``n_max`` and ``rtol``: period n is the smallest n <= n_max with
      max_k |P_{k+n} - P_k| <= rtol × (peak-to-peak of the channel over the window); choose rtol
      above the residual transient (1e-3 for 500 settling periods of a lightly damped model).
    * ``lyapunov``: also compute the model's largest Lyapunov exponent over
      ``lyapunov_periods`` (only where no period was found) and label
      λ T > ``lyapunov_tol`` chaotic, |λ T| <= tol quasi-periodic, λ T < -tol long-period
      (a period > n_max or an unfinished transient); T is the strobe period.
    """

    settle_periods: int = 300
    record_periods: int = 64
    samples_per_period: int = 16
    channels: tuple[str, ...] | None = None
    n_max: int = 12
    rtol: float = 1e-3
    warmup_periods: int = 1000
    lyapunov: bool = False
    lyapunov_periods: int = 300
    lyapunov_tol: float = 0.01

    def validate(self) -> None:
        """Raise :class:`SweepError` naming the bad knob."""
        for name in ("settle_periods", "warmup_periods"):
            if getattr(self, name) < 0:
                raise SweepError(f"{name}: must be >= 0 (got {getattr(self, name)})")
        if self.n_max < 1:
            raise SweepError(f"n_max: must be >= 1 (got {self.n_max})")
        if self.record_periods < 2 * self.n_max:
            raise SweepError(f"record_periods: must be >= 2 n_max = {2 * self.n_max} "
                             f"(got {self.record_periods})")
        if self.samples_per_period < 1:
            raise SweepError(f"samples_per_period: must be >= 1 (got {self.samples_per_period})")
        if not 0.0 < self.rtol < 1.0:
            raise SweepError(f"rtol: must be in (0, 1) (got {self.rtol:g})")
        if self.lyapunov and self.lyapunov_periods < 1:
            raise SweepError(f"lyapunov_periods: must be >= 1 (got {self.lyapunov_periods})")


@dataclass(frozen=True)
class Branch:
    """One unit of work: parameter values run in this order, carrying the state."""

    direction: str
    values: np.ndarray
    warmup: int | None = None
    """Settling periods of the first step (None: ``SweepSettings.warmup_periods``)."""


@dataclass(frozen=True)
class StepResult:
    """What one sweep step produced (picklable; assembled into a :class:`SweepResult`)."""

    value: float
    poincare: np.ndarray
    minimum: float
    maximum: float
    mean: float
    period: int
    regime: str
    lyapunov: float
    strobe_period: float


@dataclass(frozen=True)
class PeriodResult:
    """Period detection on a set of stroboscopic points."""

    period: int
    """Smallest n <= n_max with P_{k+n} ≈ P_k, 0 if none."""
    n_clusters: int
    """Distinct points within tolerance (equals ``period`` for a clean period-n orbit)."""
    residual: np.ndarray
    """max_k |P_{k+n} - P_k| / scale for n = 1..n_max (how close each lag comes)."""


def classify_period(points: np.ndarray, scale: np.ndarray | float, n_max: int = 12,
                    rtol: float = 1e-3) -> PeriodResult:
    """Detect a period-n orbit in stroboscopic points ``points`` (N, d).

    Algorithm: the points are divided by ``scale`` (per channel, e.g. the peak-to-peak of each
    channel over the recorded window, so that a period-1 orbit whose points coincide is judged
    against its own amplitude), then for n = 1..n_max the largest return distance
    max_k ||P_{k+n} - P_k||_∞ is compared with ``rtol``; the first n that passes is the period.
    Clusters are counted greedily with the same tolerance (a period-n orbit has n clusters;
    a quasi-periodic or chaotic set has about as many clusters as points).
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    if P.shape[0] == 1 and np.ndim(points) == 1:
        P = P.T
    if P.shape[0] < 2 * n_max:
        raise SweepError(f"points: need at least 2 n_max = {2 * n_max} points (got {P.shape[0]})")
    s = np.broadcast_to(np.asarray(scale, dtype=float), (P.shape[1],)).copy()
    s[~(s > 0.0)] = 1.0
    Z = P / s
    res = np.array([np.max(np.abs(Z[n:] - Z[:-n])) for n in range(1, n_max + 1)])
    hit = np.nonzero(res <= rtol)[0]
    period = int(hit[0] + 1) if hit.size else 0
    centres: list[np.ndarray] = []
    for z in Z:
        if not any(np.max(np.abs(z - c)) <= rtol for c in centres):
            centres.append(z)
    return PeriodResult(period=period, n_clusters=len(centres), residual=res)


def regime_label(period: int, lyap_per_period: float = math.nan, tol: float = 0.01) -> str:
    """'period-n', or without a period: 'chaotic' / 'quasi-periodic' / 'long-period' by λT."""
    if period > 0:
        return f"period-{period}"
    if not math.isfinite(lyap_per_period):
        return "quasi/chaotic"
    if lyap_per_period > tol:
        return "chaotic"
    if lyap_per_period >= -tol:
        return "quasi-periodic"
    return "long-period"


@dataclass(frozen=True)
class SweepResult:
    """A bifurcation sweep: one row per (direction, step)."""

    model: str
    param: str
    """Swept parameter (the model's speed parameter for a speed sweep)."""
    channels: tuple[str, ...]
    values: np.ndarray
    """(n,) parameter value of each row."""
    direction: np.ndarray
    """(n,) 'forward' or 'backward'."""
    poincare: tuple[np.ndarray, ...]
    """Per row, the (record_periods, len(channels)) stroboscopic points (empty if diverged)."""
    minimum: np.ndarray
    maximum: np.ndarray
    mean: np.ndarray
    period: np.ndarray
    """(n,) detected period (0 none, -1 diverged)."""
    regime: tuple[str, ...]
    lyapunov: np.ndarray
    """(n,) largest Lyapunov exponent [1/s] (NaN where not computed)."""
    strobe_period: np.ndarray
    """(n,) stroboscopic period [s]."""
    settings: SweepSettings = field(default_factory=SweepSettings)

    @property
    def amplitude(self) -> np.ndarray:
        """Half the peak-to-peak of the first channel over each recorded window."""
        return 0.5 * (self.maximum - self.minimum)

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def branch(self, direction: str) -> SweepResult:
        """The rows of one direction, in sweep order."""
        if direction not in DIRECTIONS:
            raise SweepError(f"direction: must be one of {DIRECTIONS} (got {direction!r})")
        idx = np.nonzero(self.direction == direction)[0]
        return self._take(idx)

    def at(self, value: float, direction: str = "forward") -> int:
        """Row index of the step nearest ``value`` in ``direction``."""
        idx = np.nonzero(self.direction == direction)[0]
        if idx.size == 0:
            raise SweepError(f"direction: no {direction} rows in this sweep")
        return int(idx[np.argmin(np.abs(self.values[idx] - value))])

    def _take(self, idx: np.ndarray) -> SweepResult:
        return dataclasses.replace(
            self, values=self.values[idx], direction=self.direction[idx],
            poincare=tuple(self.poincare[i] for i in idx), minimum=self.minimum[idx],
            maximum=self.maximum[idx], mean=self.mean[idx], period=self.period[idx],
            regime=tuple(self.regime[i] for i in idx), lyapunov=self.lyapunov[idx],
            strobe_period=self.strobe_period[idx])

    def to_csv(self, path: str | Path, points: bool = True) -> Path:
        """Write the sweep as CSV and return the path.

        ``points=True``: one line per Poincaré point (long format, for bifurcation plots):
        ``direction, value, regime, period, amplitude, mean, lyapunov, k, <channels...>``.
        ``points=False``: one line per step (the same columns without ``k`` and the points).
        """
        p = Path(path)
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            head = ["direction", self.param, "regime", "period", f"amplitude_{self.channels[0]}",
                    f"mean_{self.channels[0]}", "lyapunov_per_s"]
            w.writerow(head + (["k", *self.channels] if points else []))
            for i in range(len(self)):
                row = [self.direction[i], repr(float(self.values[i])), self.regime[i],
                       int(self.period[i]), repr(float(self.amplitude[i])),
                       repr(float(self.mean[i])), repr(float(self.lyapunov[i]))]
                if not points:
                    w.writerow(row)
                    continue
                for k, pt in enumerate(self.poincare[i]):
                    w.writerow(row + [k, *(repr(float(v)) for v in pt)])
        return p

    @classmethod
    def from_branches(cls, model: str, param: str, settings: SweepSettings,
                      branches: Sequence[Branch], results: Sequence[Sequence[StepResult]],
                      channels: tuple[str, ...] | None = None) -> SweepResult:
        """Assemble branch results (in plan order) into one result.

        ``channels`` defaults to ``settings.channels`` (set them explicitly when the branches
        ran elsewhere, e.g. under Dask, so that the column names are known).
        """
        channels = channels if channels is not None else settings.channels
        if not channels:
            raise SweepError("channels: give the recorded channel names (settings.channels)")
        rows: list[tuple[str, StepResult]] = []
        for b, res in zip(branches, results):
            rows.extend((b.direction, r) for r in res)
        return cls(
            model=model, param=param, channels=tuple(channels),
            values=np.array([r.value for _, r in rows], dtype=float),
            direction=np.array([d for d, _ in rows], dtype=object),
            poincare=tuple(r.poincare for _, r in rows),
            minimum=np.array([r.minimum for _, r in rows], dtype=float),
            maximum=np.array([r.maximum for _, r in rows], dtype=float),
            mean=np.array([r.mean for _, r in rows], dtype=float),
            period=np.array([r.period for _, r in rows], dtype=int),
            regime=tuple(r.regime for _, r in rows),
            lyapunov=np.array([r.lyapunov for _, r in rows], dtype=float),
            strobe_period=np.array([r.strobe_period for _, r in rows], dtype=float),
            settings=settings)


# ----------------------------------------------------------------------------- planning


def plan_branches(values: Sequence[float] | np.ndarray, directions: Sequence[str] = DIRECTIONS,
                  chunks: int = 1, warmup: int | None = None) -> list[Branch]:
    """Split a sweep into branches: each direction, cut into ``chunks`` contiguous pieces.

    ``values`` are taken in the given order for 'forward' and reversed for 'backward'. A chunk
    other than the first of its direction starts from the model's initial state, so it gets
    ``warmup`` settling periods at its first value (None: ``SweepSettings.warmup_periods``);
    more chunks parallelise better but break the continuation at the chunk borders (a jump
    that depends on the history can be missed there).
    """
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        raise SweepError("values: need at least one parameter value")
    if not np.all(np.isfinite(v)):
        raise SweepError("values: must be finite")
    if chunks < 1 or chunks > v.size:
        raise SweepError(f"chunks: must be in 1..{v.size} (got {chunks})")
    out = []
    for d in directions:
        if d not in DIRECTIONS:
            raise SweepError(f"directions: each must be one of {DIRECTIONS} (got {d!r})")
        seq = v if d == "forward" else v[::-1]
        for piece in np.array_split(seq, chunks):
            out.append(Branch(direction=d, values=piece.copy(), warmup=warmup))
    return out


# ----------------------------------------------------------------------------- the worker


def _model_for(cls: type[SweepModel], params: Any, param: str | None,
               value: float) -> tuple[SweepModel, float]:
    if param is None or param == cls.speed_parameter:
        return cls(params), float(value)
    field_type = {f.name: f.type for f in dataclasses.fields(params)}.get(param)
    v: Any = int(round(value)) if field_type in (int, "int") else float(value)
    model = cls(dataclasses.replace(params, **{param: v}))
    return model, float(model.nominal_speed)


def _strobe_setup(model: SweepModel, speed: float) -> tuple[float, int, int]:
    """(strobe period T [s], angle column, speed column) of the model at ``speed``."""
    sh = model.shafts[0] if model.shafts else None
    ia = model.channel_index(sh.angle_channel) if sh else -1
    isp = model.channel_index(sh.speed_channel) if sh else -1
    if speed == 0.0:
        raise SweepError("values: a stroboscopic section needs a non-zero speed")
    return float(model.strobe_period(speed)), ia, isp


def _settle(model: SweepModel, state: np.ndarray, t: float, n: int, dt: float,
            speed: float) -> tuple[float, np.ndarray | None]:
    last = None
    while n > 0:
        k = min(n, _MAX_BLOCK)
        blk = model.advance(state, t, k, dt, speed, speed)
        t += k * dt
        n -= k
        last = blk.y[-1]
    return t, last


def _align(model: SweepModel, state: np.ndarray, t: float, last: np.ndarray | None,
           ia: int, isp: int, T: float, speed: float) -> float:
    """Advance to the next multiple of 2π of the first shaft's angle (fixed section phase)."""
    if last is None or ia < 0:
        return t
    ang, w = float(last[ia]), float(last[isp])
    if not (math.isfinite(ang) and math.isfinite(w)) or w == 0.0:
        return t
    target = 2.0 * math.pi * math.ceil(ang / (2.0 * math.pi) - 1e-12)
    dt = (target - ang) / w
    if 1e-12 * T < dt < 1.5 * T:
        model.advance(state, t, 1, dt, speed, speed)
        t += dt
    return t


def run_branch(cls: type[SweepModel], params: Any, param: str | None,
               values: Sequence[float] | np.ndarray,
               settings: SweepSettings, warmup: int | None = None,
               state0: np.ndarray | None = None, progress: Any = None) -> list[StepResult]:
    """Run one branch of a sweep in this process (the picklable worker function).

    ``cls`` is the model class and ``params`` its params dataclass (the worker rebuilds the
    model, so nothing compiled is pickled). Steps through ``values`` in order;
    the state is carried from step to step (first step: ``state0`` or the model's initial state,
    settled for ``warmup`` periods). After a divergence the row is marked 'diverged' and the
    branch restarts from the initial state. ``progress`` may be a queue that receives one item
    per finished step.
    """
    settings.validate()
    spp = settings.samples_per_period
    state: np.ndarray | None = None if state0 is None else np.array(state0, dtype=float)
    first = True
    out: list[StepResult] = []
    for value in values:
        mdl, speed = _model_for(cls, params, param, float(value))
        chans = settings.channels or tuple(mdl.strobe_channels) or (mdl.channels[0].name,)
        cols = [mdl.channel_index(c) for c in chans]
        if state is None:
            state = np.array(mdl.initial_state(), dtype=float)
            first = True
        n_settle = (settings.warmup_periods if warmup is None else warmup) if first \
            else settings.settle_periods
        try:
            T, ia, isp = _strobe_setup(mdl, speed)
            dt = T / spp
            t, last = _settle(mdl, state, 0.0, n_settle * spp, dt, speed)
            if last is None:  # no settling: one sample to read the keyphasor
                t, last = _settle(mdl, state, t, 1, dt, speed)
            t = _align(mdl, state, t, last, ia, isp, T, speed)
            blk = mdl.advance(state, t, settings.record_periods * spp, dt, speed, speed)
            t += settings.record_periods * dt * spp
            Y = blk.y[:, cols]
            pts = Y[spp - 1::spp]
            scale = np.ptp(Y, axis=0)
            per = classify_period(pts, scale, settings.n_max, settings.rtol).period
            lam = math.nan
            if settings.lyapunov and per == 0:
                lam = float(mdl.lyapunov(state, t, settings.lyapunov_periods * T, speed))
            regime = regime_label(per, lam * T, settings.lyapunov_tol)
            out.append(StepResult(value=float(value), poincare=pts.copy(),
                                  minimum=float(Y[:, 0].min()), maximum=float(Y[:, 0].max()),
                                  mean=float(Y[:, 0].mean()), period=per, regime=regime,
                                  lyapunov=lam, strobe_period=T))
            first = False
        except DivergenceError:
            out.append(StepResult(value=float(value), poincare=np.empty((0, len(cols))),
                                  minimum=math.nan, maximum=math.nan, mean=math.nan, period=-1,
                                  regime="diverged", lyapunov=math.nan, strobe_period=math.nan))
            state = None
        if progress is not None:
            progress.put(1)
    return out


# ----------------------------------------------------------------------------- the driver


def _resolve(model: type[SweepModel] | SweepModel,
             params: Any) -> tuple[type[SweepModel], Any, SweepModel]:
    if isinstance(model, type):
        p = model.params_type() if params is None else params  # type: ignore[attr-defined]
        return model, p, model(p)
    return type(model), model.params if params is None else params, model


def bifurcation_sweep(model: type[SweepModel] | SweepModel, values: Sequence[float] | np.ndarray,
                      param: str | None = None, *, params: Any = None,
                      directions: Sequence[str] = DIRECTIONS,
                      settings: SweepSettings | None = None, n_workers: int | None = None,
                      chunks: int = 1, warmup: int | None = None, progress: bool | None = None,
                      state0: np.ndarray | None = None, executor: Executor | None = None
                      ) -> SweepResult:
    """Bifurcation sweep of ``model`` over ``values`` of ``param``, forward and backward.

    ``model``: a model class (with ``params``, default its nominal ones) or an instance.
    ``param``: None or the model's speed parameter for a speed sweep (values in the model's
    speed unit), else the name of a params field (e.g. ``'omega_i'`` for ``gear_pair``).
    ``directions``: which branches ('forward' runs ``values`` in the given order, 'backward'
    reversed). ``chunks``: contiguous pieces per direction (see :func:`plan_branches`).
    ``n_workers``: processes (default: min(branches, CPU count); 1 runs in this process).
    ``progress``: tqdm bar (None: only when stderr is a TTY). ``state0``: initial state of the
    first chunk of every direction (default: the model's ``initial_state()``). ``executor``:
    run the branches there instead (a ``concurrent.futures.Executor``, e.g. a Dask client's
    :func:`~rotor_twin.integrate.cluster.dask_executor`; ``n_workers`` is then ignored and the
    bar advances per finished branch). The rows do not depend on where the branches ran.
    Returns a :class:`SweepResult` (forward rows first, then backward rows).
    """
    settings = settings or SweepSettings()
    settings.validate()
    cls, p, probe = _resolve(model, params)
    name = cls.name
    if param is not None and param != probe.speed_parameter and param not in {
            f.name for f in dataclasses.fields(p)}:
        raise SweepError(f"param: {param!r} is neither the speed parameter "
                         f"{probe.speed_parameter!r} nor a field of {type(p).__name__}")
    chans = settings.channels or tuple(probe.strobe_channels) or (probe.channels[0].name,)
    for c in chans:
        try:
            probe.channel_index(c)
        except KeyError:
            raise SweepError(f"channels: {name} has no channel {c!r} "
                             f"(allowed: {', '.join(ch.name for ch in probe.channels)})") from None
    settings = dataclasses.replace(settings, channels=tuple(chans))
    branches = plan_branches(values, directions, chunks, warmup)
    starts = [state0 if (i == 0 or branches[i - 1].direction != b.direction) else None
              for i, b in enumerate(branches)]
    total = sum(len(b.values) for b in branches)
    workers = min(len(branches), os.cpu_count() or 1) if n_workers is None else int(n_workers)
    if workers < 1:
        raise SweepError(f"n_workers: must be >= 1 (got {n_workers})")
    pname = param if param is not None else probe.speed_parameter
    disable = (not sys.stderr.isatty()) if progress is None else (not progress)
    bar = tqdm(total=total, desc=f"sweep {name}.{pname}", unit="step", disable=disable)
    try:
        if executor is not None:
            results = _run_on(executor, cls, p, param, branches, starts, settings, bar)
        elif workers == 1:
            q: Any = _BarQueue(bar)
            results = [run_branch(cls, p, param, b.values, settings, b.warmup, s0, q)
                       for b, s0 in zip(branches, starts)]
        else:
            results = _run_parallel(cls, p, param, branches, starts, settings, workers, bar)
    finally:
        bar.close()
    return SweepResult.from_branches(name, pname, settings, branches, results, tuple(chans))


class _BarQueue:
    """In-process stand-in for the progress queue: advances the bar directly."""

    def __init__(self, bar: Any) -> None:
        self.bar = bar

    def put(self, n: int) -> None:
        self.bar.update(n)


def _run_parallel(cls: type[SweepModel], p: Any, param: str | None, branches: list[Branch],
                  starts: list[np.ndarray | None], settings: SweepSettings, workers: int,
                  bar: Any) -> list[list[StepResult]]:
    ctx = multiprocessing.get_context("spawn")
    with ctx.Manager() as manager:
        q = manager.Queue()
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futs = [pool.submit(run_branch, cls, p, param, b.values, settings, b.warmup, s0, q)
                    for b, s0 in zip(branches, starts)]
            pending = set(futs)
            while pending:
                done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(q, bar)
                for f in done:
                    f.result()  # re-raise a worker's exception here
            _drain(q, bar)
            return [f.result() for f in futs]


def _run_on(executor: Executor, cls: type[SweepModel], p: Any, param: str | None,
            branches: list[Branch], starts: list[np.ndarray | None], settings: SweepSettings,
            bar: Any) -> list[list[StepResult]]:
    """The branches on a given executor (no progress queue across machines: per branch)."""
    futs = [executor.submit(run_branch, cls, p, param, b.values, settings, b.warmup, s0, None)
            for b, s0 in zip(branches, starts)]
    size = {f: len(b.values) for f, b in zip(futs, branches)}
    for f in as_completed(futs):
        f.result()  # re-raise a worker's exception here
        bar.update(size[f])
    return [f.result() for f in futs]


def _drain(q: Any, bar: Any) -> None:
    while True:
        try:
            bar.update(q.get_nowait())
        except queue_mod.Empty:
            return
