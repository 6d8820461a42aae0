"""Dual-rotor-bearing-casing system with a Hertz inter-shaft bearing (Chen, Hou et al. 2024)."""
from __future__ import annotations

from rotor_twin.models.dual_rotor.linear import CriticalSpeeds
from rotor_twin.models.dual_rotor.model import DualRotor
from rotor_twin.models.dual_rotor.params import DualRotorParams

__all__ = ["CriticalSpeeds", "DualRotor", "DualRotorParams"]
