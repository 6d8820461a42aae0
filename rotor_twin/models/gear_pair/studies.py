"""Dimensionless studies of the gear pair: strobing at a constant excitation frequency ω.

The validation of the paper's regimes (period-1, the 1/3 sub-harmonic, chaos, the jump near
ω = 1, the period-doubling route of the stiff bearings) settles and strobes the model at a
dimensionless ω, with the same arithmetic as the Benettin tangent integration
(:meth:`GearPair.lyapunov_dimensionless`), so that a strobed run and the tangent see one
trajectory.
"""
from __future__ import annotations

import math

import numpy as np

from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_pair.equations import N_STATE
from rotor_twin.models.gear_pair.kernel import strobe_states
from rotor_twin.models.gear_pair.model import GearPair

__all__ = ["strobe_dimensionless"]


def strobe_dimensionless(model: GearPair, state: np.ndarray, omega: float, n_periods: int,
                         n_per: int = 1, substeps: int | None = None) -> np.ndarray:
    """Advance ``n_periods`` excitation periods at constant ω; return the period-end states.

    Dimensionless fast path (no SI outputs kept): ``n_per`` output intervals per period times
    ``substeps`` RKB5 steps (default: ``steps_per_mesh`` steps per period), with sin() of every
    stage phase (``kernel.strobe_states`` with the arithmetic of
    ``kernel.rkb5_block_exact_phase``; :meth:`GearPair.stroboscopic` rotates the
    phase like :meth:`GearPair.advance`). ``state`` is updated in place. Returns an
    ``(n_periods, 7)`` array; raises :class:`DivergenceError` if the run diverges.
    """
    if omega <= 0.0:
        raise ValueError(f"omega: must be > 0 (got {omega:g})")
    if substeps is None:
        substeps = max(1, int(math.ceil(model.params.steps_per_mesh / n_per)))
    P = np.empty((n_periods, N_STATE))
    done = strobe_states(state, model.packed(), 2.0 * math.pi / omega / n_per, int(n_per),
                         int(substeps), float(omega), int(n_periods), P, True, math.inf)
    if done < n_periods or not np.all(np.isfinite(P)):
        raise DivergenceError(model.name, 0.0, f"diverged after {done} excitation periods")
    return P
