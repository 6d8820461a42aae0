"""Paper 002: spur gear pair with bearing clearances and backlash (``docs/models/gear_pair.md``).

``params`` (the paper's parameter table), ``equations`` (eqs. 11-14 once: the right-hand side of
a contact piece, its Jacobian, the SI outputs), ``kernel`` (the compiled edge-locating RKB5
blocks), ``model`` (:class:`GearPair`), ``studies`` (dimensionless strobing for studies).
"""
from __future__ import annotations

from rotor_twin.models.gear_pair.model import GearPair
from rotor_twin.models.gear_pair.params import GearPairParams

__all__ = ["GearPair", "GearPairParams"]
