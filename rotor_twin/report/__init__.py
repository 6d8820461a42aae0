"""Pictures rotor engineers read: the report of a recorded run and the plots of a sweep.

* :func:`write_report` (``rotor-twin report BAG``): time traces with the flags, orbits with
  keyphasor dots, amplitude and full spectra with order/combination labels, the waterfall of a
  run-up, the Poincaré section and the Lyapunov exponent and regime over time, as PNG files and
  one self-contained HTML page (see ``docs/report.md``).
* :func:`write_sweep_plots` (``rotor-twin sweep CONFIG``): bifurcation diagram and
  amplitude-frequency curve of a :class:`rotor_twin.integrate.sweep.SweepResult`, forward and
  backward, as PNG and CSV.
* :mod:`rotor_twin.report.figures`: the figure functions themselves (numpy arrays in, a
  matplotlib Figure out), for notebooks; :mod:`rotor_twin.report.panels` lays out the
  report's panels from a bag and its diagnostics, :mod:`rotor_twin.report.html` writes them.
"""
from __future__ import annotations

from typing import Any

from rotor_twin.report.errors import NoSignalError, ReportError

_LAZY = {"PeakLabel": "panels", "ReportResult": "html", "write_report": "html",
         "SweepPlots": "sweep_plots", "write_sweep_plots": "sweep_plots"}


def __getattr__(name: str) -> Any:
    """Import the plotting modules (matplotlib, the analysis stack) only when used, so that
    ``rotor-twin`` sub-commands that draw nothing start fast."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"rotor_twin.report.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'rotor_twin.report' has no attribute {name!r}")

__all__ = ["NoSignalError", "PeakLabel", "ReportError", "ReportResult", "SweepPlots",
           "write_report", "write_sweep_plots"]
