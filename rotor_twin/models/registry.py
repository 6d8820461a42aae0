"""The model registry: scenario ``model.name`` -> model class (imported lazily)."""
from __future__ import annotations

import importlib

from rotor_twin.models.base import DrivetrainModel

MODELS: dict[str, str] = {
    "gear_coupling_rotor": "rotor_twin.models.gear_coupling_rotor:GearCouplingRotor",
    "mhd_bearing_rotor": "rotor_twin.models.mhd_bearing_rotor:MHDBearingRotor",
    "gear_pair": "rotor_twin.models.gear_pair:GearPair",
    "spiral_bevel": "rotor_twin.models.spiral_bevel:SpiralBevel",
    "dual_rotor": "rotor_twin.models.dual_rotor:DualRotor",
    "jeffcott_rub": "rotor_twin.models.jeffcott_rub:JeffcottRub",
}


def model_class(name: str) -> type[DrivetrainModel]:
    """The class registered as ``name`` (KeyError naming the known models otherwise)."""
    try:
        target = MODELS[name]
    except KeyError:
        raise KeyError(f"unknown model {name!r} (known: {', '.join(sorted(MODELS))})") from None
    module, _, cls = target.partition(":")
    return getattr(importlib.import_module(module), cls)
