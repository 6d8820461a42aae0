"""rotor-twin: a ROS 2 digital twin of nonlinear rotor and gear drivetrains."""
from __future__ import annotations

from rotor_twin import numba_cache

__version__ = "0.1.0"

numba_cache.configure()  # before any kernel module imports numba: see rotor_twin/numba_cache.py
