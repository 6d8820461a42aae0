"""Rotor in a magneto-hydrodynamic bearing (paper 001): oil film + electromagnetic control.

Modules: :mod:`.params` (the parameter table and its packed vector), :mod:`.oil_film` (the
π-film force law and the static equilibrium on the film), :mod:`.equations` (the equations of
motion, written once), :mod:`.kernel` (the compiled integrators), :mod:`.model` (the
:class:`MHDBearingRotor`), :mod:`.studies` (linearisation, multiple scales of Eq. (1)).
"""
from __future__ import annotations

from rotor_twin.models.mhd_bearing_rotor.model import MHDBearingRotor
from rotor_twin.models.mhd_bearing_rotor.params import MHDBearingRotorParams

__all__ = ["MHDBearingRotor", "MHDBearingRotorParams"]
