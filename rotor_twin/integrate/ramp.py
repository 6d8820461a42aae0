"""The driven speed inside a block: a linear ramp from ``s0`` to ``s1`` (the one copy).

Every block kernel receives the speed at the block's start and end; shaft and mesh angles are
states, so a ramp keeps a continuous phase. Compiled inline into the kernels that call it.
"""
from __future__ import annotations

from numba import njit

__all__ = ["ramp_speed"]


@njit(inline="always")
def ramp_speed(t: float, t0: float, T: float, s0: float, s1: float) -> float:  # pragma: no cover
    """Speed at ``t`` of a ramp from ``s0`` at ``t0`` to ``s1`` at ``t0 + T`` (``s1`` if T <= 0)."""
    if T <= 0.0:
        return s1
    return s0 + (s1 - s0) * (t - t0) / T
