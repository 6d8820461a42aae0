"""Jeffcott (Laval) rotor with rotor–stator rub: clearance, contact stiffness, Coulomb friction."""
from __future__ import annotations

from rotor_twin.models.jeffcott_rub.model import JeffcottRub
from rotor_twin.models.jeffcott_rub.params import JeffcottRubParams

__all__ = ["JeffcottRub", "JeffcottRubParams"]
