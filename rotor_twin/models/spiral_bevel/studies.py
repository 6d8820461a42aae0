"""Studies of the spiral bevel model (paper 003): the quasi-static frequency sweep of §3.2.

:func:`frequency_sweep` steps the pinion speed through the paper's frequency axis with
continuation (the final state of one frequency starts the next) and records, per frequency, the
min/max/RMS of the mesh deflection, the contact fractions and the stroboscopic points: the data
behind the paper's amplitude-frequency diagrams and its Table 4 (separation and back-side
contact bands). :func:`~rotor_twin.models.spiral_bevel.modes.modal_analysis` (Tables 2-3) is
re-exported here.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rotor_twin.models.spiral_bevel.model import SpiralBevel
from rotor_twin.models.spiral_bevel.modes import ModalResult, modal_analysis

__all__ = ["ModalResult", "SweepPoint", "SweepResult", "frequency_sweep", "modal_analysis",
           "poincare_period"]


@dataclass(frozen=True)
class SweepPoint:
    """Steady response at one frequency of a sweep (recorded after the transient)."""

    ratio: float
    """omega_m / omega_ref (the paper's frequency axis, see :meth:`SpiralBevel.frequency_ratio`)."""
    x_min: float
    """min of (lambda - e)/b over the record (the paper's min(lambda-bar), Table 4)."""
    x_max: float
    """max of (lambda - e)/b over the record."""
    x_rms: float
    """RMS of lambda/b over the record (the paper's amplitude-frequency diagrams)."""
    separated: float
    """fraction of the record with contact loss (contact state 0)."""
    backside: float
    """fraction of the record in back-flank contact (contact state -1)."""
    poincare: np.ndarray
    """(n_record, 2) stroboscopic points (lambda/b, lambda'/b per tau) once per mesh period."""
    period: int
    """smallest k with P_{i+k} = P_i over the record (1: period-1, ...), 0 if none up to 32."""


@dataclass(frozen=True)
class SweepResult:
    """A quasi-static frequency sweep with continuation (forward or backward)."""

    ratio: np.ndarray
    points: list[SweepPoint]
    state: np.ndarray
    """final state (to continue the sweep)."""

    def column(self, name: str) -> np.ndarray:
        """One scalar field of all points as an array (e.g. ``"x_min"``)."""
        return np.array([getattr(q, name) for q in self.points])

    def bands(self, name: str = "x_min", below: float = 1.0) -> list[tuple[float, float]]:
        """Contiguous runs of points with ``name < below``: (first, last) ratios in sweep order."""
        v = self.column(name) < below
        out: list[tuple[float, float]] = []
        start = None
        for i, flag in enumerate(v):
            if flag and start is None:
                start = i
            if not flag and start is not None:
                out.append((float(self.ratio[start]), float(self.ratio[i - 1])))
                start = None
        if start is not None:
            out.append((float(self.ratio[start]), float(self.ratio[-1])))
        return out


def poincare_period(P: np.ndarray, scale: float, rtol: float = 1e-5, kmax: int = 32) -> int:
    """Smallest k <= kmax such that the stroboscopic sequence repeats after k points, else 0.

    ``P`` is (n, d); the test is ``max_i |P_{i+k} - P_i| <= rtol * scale``. Pass as ``scale``
    the peak-to-peak range of the sampled signal over the record (so that round-off in the
    strobe phase and the last traces of the transient do not count) and choose ``rtol`` above
    that residue; 1e-5 suits records taken after a few hundred damped mesh periods.
    """
    n = P.shape[0]
    tol = rtol * max(scale, 1e-12)
    for k in range(1, min(kmax, n - 1) + 1):
        if np.max(np.abs(P[k:] - P[:-k])) <= tol:
            return k
    return 0



def frequency_sweep(model: SpiralBevel, ratios: Sequence[float] | np.ndarray,
                    n_transient: int = 2000, n_record: int = 200,
                    state: np.ndarray | None = None, per_period: int = 64) -> SweepResult:
    """Quasi-static frequency sweep of ``model`` with continuation, as in the paper's §3.2.

    For each frequency ratio (in the given order: increasing = the paper's "forward",
    decreasing = "backward"; see :meth:`SpiralBevel.frequency_ratio`) the pinion speed is held
    constant, ``n_transient`` mesh periods are integrated and dropped (the paper drops 10000),
    then ``n_record`` periods are sampled ``per_period`` times per period for min/max/RMS of the
    mesh deflection, the contact fractions and the stroboscopic (Poincaré) points. The final
    state of each frequency starts the next one (``state``: the first start, default the static
    equilibrium). ``per_period`` sets how finely min/max are resolved (relative error
    ~ (pi/per_period)^2 of the oscillation amplitude).
    """
    ratios = np.asarray(ratios, dtype=float)
    y = model.equilibrium() if state is None else np.array(state, dtype=float)
    b = model.params.b
    i_dte, i_x, i_c, i_v = (model.channel_index(n) for n in ("dte", "x_mesh", "contact", "dte_dot"))
    w = model.params.omega_n
    pts = []
    for rr in ratios:
        sp = model.speed_for_ratio(float(rr))
        y[-1] = math.fmod(y[-1], 2.0 * math.pi)  # keep the strobe phase exact (no round-off drift)
        n = math.ceil(model.steps_per_period(sp) / per_period) * per_period
        if n_transient > 0:
            model.stroboscopic(y, sp, n_transient, steps=n)
        blk = model.mesh_aligned_block(y, sp, n_record, per_period=per_period, steps=n)
        x = blk.y[:, i_x] / b
        c = blk.y[:, i_c]
        d = blk.y[:, i_dte] / b
        v = blk.y[:, i_v] / (b * w)
        P = np.column_stack([blk.y[per_period - 1::per_period, i_dte] / b,
                             blk.y[per_period - 1::per_period, i_v] / (b * w)])
        pts.append(SweepPoint(ratio=float(rr), x_min=float(x.min()), x_max=float(x.max()),
                              x_rms=float(np.sqrt(np.mean((blk.y[:, i_dte] / b) ** 2))),
                              separated=float(np.mean(c == 0)), backside=float(np.mean(c == -1)),
                              poincare=P,
                              period=poincare_period(P, max(np.ptp(d), np.ptp(v)))))
    return SweepResult(ratio=ratios, points=pts, state=y)

