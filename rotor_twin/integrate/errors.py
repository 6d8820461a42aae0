"""Error family of :mod:`rotor_twin.integrate`."""
from __future__ import annotations

from rotor_twin.errors import ModelError, RotorTwinError


class IntegrateError(RotorTwinError):
    """Base of every error raised by the integrators, shooting and continuation."""


class ShootingError(IntegrateError):
    """Newton shooting for a periodic orbit did not converge (the message says why)."""


class SweepError(IntegrateError, ValueError):
    """A bifurcation sweep was given a bad knob or value (the message names it)."""


class DivergenceError(ModelError):
    """The integration left the physically meaningful region (non-finite or beyond a bound)."""

    def __init__(self, model: str, t: float, detail: str = "") -> None:
        self.model = model
        self.t = t
        msg = f"{model}: integration diverged at t = {t:.6g} s"
        super().__init__(msg + (f" ({detail})" if detail else ""))
