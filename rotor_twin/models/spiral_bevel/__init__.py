"""Spiral bevel gear pair, pure torsional system with backlash and time-varying mesh stiffness.

Paper 003, "Spiral Bevel Gears: bifurcation and chaos analyses of pure torsional system". The
package: ``params.py`` (Table 9, packing), ``mesh_stiffness.py`` (Table 11 and its Fourier fit),
``equations.py`` (Eqs. 6-28, written once), ``kernel.py`` (event-aware RK4 and Benettin),
``modes.py`` (linear modes, Tables 2-3), ``model.py`` (:class:`SpiralBevel`), ``studies.py``
(the frequency sweep of §3.2, Table 4).
"""
from __future__ import annotations

from rotor_twin.models.spiral_bevel.model import PAPER, SpiralBevel
from rotor_twin.models.spiral_bevel.modes import ModalResult, modal_analysis
from rotor_twin.models.spiral_bevel.params import (
    SpiralBevelParams,
    params_table,
    shaft_stiffness_eq3,
)
from rotor_twin.models.spiral_bevel.studies import (
    SweepPoint,
    SweepResult,
    frequency_sweep,
    poincare_period,
)

__all__ = ["PAPER", "ModalResult", "SpiralBevel", "SpiralBevelParams", "SweepPoint",
           "SweepResult", "frequency_sweep", "modal_analysis", "params_table", "poincare_period",
           "shaft_stiffness_eq3"]
