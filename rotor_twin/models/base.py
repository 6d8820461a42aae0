"""What every drivetrain model offers: states, right-hand side, outputs in SI, keyphasors.

A model is pure numerics (no ROS). The simulator node, the offline ``simulate`` command, the
sweeps and the tests all drive a model through the same small interface:

* ``channels``: the output channels, each with a name, an SI unit, a quantity and the degree of
  freedom (DOF) it belongs to. Channels with the same ``dof`` and quantities ``position`` /
  ``velocity`` / ``effort`` map onto one ``sensor_msgs/JointState`` joint.
* ``shafts``: one keyphasor per shaft (or per gear mesh): the channel with its unwrapped rotation
  angle [rad] and the channel with its speed [rad/s].
* ``initial_state()`` and ``advance(state, t0, n_samples, dt, speed0, speed1)``: integrate a block
  of ``n_samples`` output samples spaced ``dt`` seconds, with the driven speed varying linearly
  from ``speed0`` at ``t0`` to ``speed1`` at the end of the block (speed ramps are thus piecewise
  linear and the shaft angles are integrated, never recomputed as ``Ω t``).
* ``lyapunov(state, t0, duration, speed)``: the model-based largest Lyapunov exponent (Benettin,
  tangent dynamics) in 1/s.
* ``n_state``, ``packed()``, ``equilibrium(speed)``: the length of the state vector, the float64
  parameter vector the compiled kernels read, and the stationary state (static equilibrium, or
  the stationary solution of an autonomous model) that studies start from.
* the stroboscopic protocol: ``strobe_period(speed)`` (one revolution of the first shaft unless
  the model is forced at another period, e.g. a gear mesh), ``strobe_channels`` (the channels a
  bifurcation diagram plots) and ``stroboscopic(state, speed, n_periods)`` (the states at the
  ends of ``n_periods`` such periods at constant speed). The default ``stroboscopic`` runs
  ``advance`` one period at a time; a model may override it with a faster path that gives the
  same states (the interface test compares the two).

Internally a model may be nondimensional; everything that leaves ``advance`` is SI.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rotor_twin.errors import ModelError
from rotor_twin.integrate.errors import DivergenceError

__all__ = ["QUANTITIES", "Block", "Channel", "DivergenceError", "DrivetrainModel", "ModelError",
           "Shaft", "check_block"]

QUANTITIES = ("position", "velocity", "effort", "angle", "speed", "other")


@dataclass(frozen=True)
class Channel:
    """One output channel of a model, in SI units."""

    name: str
    unit: str
    quantity: str
    dof: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if self.quantity not in QUANTITIES:
            raise ValueError(f"channel {self.name}: quantity {self.quantity!r} not in {QUANTITIES}")


@dataclass(frozen=True)
class Shaft:
    """A keyphasor source: a shaft (or a gear mesh) with its angle and speed channels.

    ``events``: publish a once-per-revolution keyphasor event for it. A physical shaft does;
    a gear mesh (one "revolution" per tooth, thousands per second) does not: its phase is a
    signal channel, which the stroboscopic sections use directly.
    """

    name: str
    angle_channel: str
    speed_channel: str
    events: bool = True


@dataclass
class Block:
    """A block of output samples: ``t`` (n,) in s and ``y`` (n, n_channels) in SI units."""

    t: np.ndarray
    y: np.ndarray


class DrivetrainModel(ABC):
    """Interface of every drivetrain model (see the module docstring)."""

    name: ClassVar[str]
    paper: ClassVar[str]
    params_type: ClassVar[type]
    speed_parameter: ClassVar[str]
    """Name of the parameter that the speed profile drives (e.g. ``Omega`` in rad/s)."""
    speed_unit: ClassVar[str] = "rad/s"
    strobe_channels: ClassVar[tuple[str, ...]] = ()
    """Channels of the stroboscopic section that a bifurcation sweep plots (default: the first)."""

    def __init__(self, params: Any) -> None:
        self.params = params

    @property
    @abstractmethod
    def channels(self) -> tuple[Channel, ...]:
        """Output channels, in the column order of ``Block.y``."""

    @property
    @abstractmethod
    def shafts(self) -> tuple[Shaft, ...]:
        """Keyphasor sources."""

    @property
    def nominal_speed(self) -> float:
        """The driven speed given by the parameters (in ``speed_unit``)."""
        return float(getattr(self.params, self.speed_parameter))

    @property
    @abstractmethod
    def n_state(self) -> int:
        """Length of the state vector that :meth:`advance` integrates."""

    @abstractmethod
    def packed(self) -> np.ndarray:
        """The float64 parameter vector that the compiled kernels read (from ``self.params``)."""

    @abstractmethod
    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """The stationary state at ``speed`` (default: nominal), a vector of length ``n_state``.

        The static equilibrium under the static loads for a forced model; the stationary
        solution (e.g. the centred or statically deflected whirl-free state) of an autonomous one.
        """

    @abstractmethod
    def initial_state(self) -> np.ndarray:
        """A state vector to start from (the model's documented default)."""

    @abstractmethod
    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate ``n_samples`` samples of spacing ``dt`` from ``t0``; update ``state`` in place.

        Samples are at ``t0 + dt, ..., t0 + n_samples*dt``. Raises :class:`DivergenceError`
        instead of returning non-finite values.
        """

    def strobe_period(self, speed: float) -> float:
        """Period [s] of the stroboscopic (Poincaré) section at ``speed``.

        Default: one revolution of the driven shaft, 2π/|speed| (speed in rad/s). A model forced
        at another period (a gear mesh) overrides it.
        """
        if not (math.isfinite(speed) and speed != 0.0):
            raise ValueError(f"speed: must be finite and non-zero for a stroboscopic period "
                             f"(got {speed!r}) [{self.speed_unit}]")
        return 2.0 * math.pi / abs(speed)

    def stroboscopic(self, state: np.ndarray, speed: float, n_periods: int,
                     t0: float = 0.0) -> np.ndarray:
        """States at the ends of ``n_periods`` strobe periods at constant ``speed``.

        ``state`` is advanced in place; returns an ``(n_periods, n_state)`` array. Raises
        :class:`DivergenceError` like :meth:`advance`.
        """
        if n_periods < 0:
            raise ValueError(f"n_periods: must be >= 0 (got {n_periods})")
        T = self.strobe_period(speed)
        out = np.empty((n_periods, self.n_state))
        for k in range(n_periods):
            self.advance(state, t0 + k * T, 1, T, speed, speed)
            out[k] = state
        return out

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Base frequencies [Hz] for order and combination labels (default: shaft speeds)."""
        s = self.nominal_speed if speed is None else speed
        return {"f_" + self.shafts[0].name: s / (2 * np.pi)} if self.shafts else {}

    def natural_frequencies(self) -> dict[str, float]:
        """Linear natural frequencies [Hz] where the model knows them (for resonance flags)."""
        return {}

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float:
        """Largest Lyapunov exponent [1/s] from the tangent dynamics (Benettin)."""
        raise NotImplementedError(f"{self.name} has no tangent dynamics")

    def channel_index(self, name: str) -> int:
        """Column of channel ``name`` in ``Block.y``."""
        for i, c in enumerate(self.channels):
            if c.name == name:
                return i
        raise KeyError(f"{self.name}: no channel {name!r}")

    def describe(self) -> dict[str, Any]:
        """A JSON-safe description (model, paper, channels, shafts) for bags and reports."""
        return {
            "model": self.name,
            "paper": self.paper,
            "speed_parameter": self.speed_parameter,
            "speed_unit": self.speed_unit,
            "channels": [{"name": c.name, "unit": c.unit, "quantity": c.quantity, "dof": c.dof}
                         for c in self.channels],
            "shafts": [{"name": s.name, "angle": s.angle_channel, "speed": s.speed_channel,
                        "events": s.events} for s in self.shafts],
            "natural_frequencies_hz": self.natural_frequencies(),
        }


def check_block(model: str, t: np.ndarray, y: np.ndarray, bound: float = np.inf) -> None:
    """Raise :class:`DivergenceError` at the first non-finite (or out-of-bound) sample."""
    bad = ~np.isfinite(y).all(axis=1)
    if np.isfinite(bound):
        bad |= (np.abs(y) > bound).any(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise DivergenceError(model, float(t[i]), "non-finite or out-of-bound output")
