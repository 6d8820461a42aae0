"""Rotor with a gear coupling: Coulomb tooth friction, self-excitation, sub-harmonic locking.

E. Brommundt, "High-Order Sub-Harmonic Synchronisation in a Rotor System with a Gear Coupling",
Technische Mechanik 24 (2004) 242-253. The parameters are in :mod:`.params`, eq. (1) in
:mod:`.equations`, the compiled kernels in :mod:`.kernel`, the model in :mod:`.model`, the
stationary solution and linear modes in :mod:`.stationary`, the shooting studies of Sects. 3-4
in :mod:`.studies`.
"""
from __future__ import annotations

from rotor_twin.models.gear_coupling_rotor.model import GearCouplingRotor
from rotor_twin.models.gear_coupling_rotor.params import GearCouplingParams

__all__ = ["GearCouplingParams", "GearCouplingRotor"]
