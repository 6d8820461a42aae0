"""Scenario YAML -> typed, validated parameters, with one-line errors that name the key.

Model parameters are dataclasses whose fields carry metadata made by :func:`param`: the paper's
symbol, the SI unit, the allowed range and the source (equation or table). :func:`build` turns a
mapping into such a dataclass, checking unknown keys, types and ranges, so that a wrong scenario
fails with e.g. ``model.params.l2: must be > 0 (got -0.8) [m]`` before any node starts.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from rotor_twin.errors import ConfigError
from rotor_twin.models.registry import MODELS, model_class
from rotor_twin.parameters import build, param, param_table

__all__ = ["Scenario", "build", "load_scenario", "param", "param_table", "parse_scenario"]


# --------------------------------------------------------------------------- scenario schema


@dataclass(frozen=True)
class ScenarioInfo:
    """Name and description of a scenario."""

    name: str = param(doc="short identifier")
    description: str = param("", doc="what the scenario shows")


@dataclass(frozen=True)
class ModelSection:
    """Which model and which parameter overrides (the rest keep the paper's nominal values)."""

    name: str = param(doc="registered model name")
    params: dict[str, Any] = param({}, doc="overrides of the model's nominal parameters")


@dataclass(frozen=True)
class SpeedProfile:
    """The driven speed over time: constant, or a linear ramp (run-up / coast-down)."""

    profile: Literal["constant", "ramp"] = param("constant")
    value: float | None = param(None, doc="constant speed (model's speed unit); default: nominal")
    start: float | None = param(None, doc="ramp start speed")
    end: float | None = param(None, doc="ramp end speed")
    t_start: float = param(0.0, unit="s", lo=0.0, doc="ramp begins")
    t_end: float = param(10.0, unit="s", lo=0.0, lo_open=True, doc="ramp ends")

    def validate(self) -> None:
        if self.profile == "ramp":
            if self.start is None or self.end is None:
                raise ValueError("start: a ramp needs both start and end")
            if self.t_end <= self.t_start:
                raise ValueError(f"t_end: must be > t_start ({self.t_start:g}) "
                                 f"(got {self.t_end:g}) [s]")

    def at(self, t: float, nominal: float) -> float:
        """Speed at simulation time ``t``."""
        if self.profile == "constant":
            return nominal if self.value is None else self.value
        assert self.start is not None and self.end is not None
        if t <= self.t_start:
            return self.start
        if t >= self.t_end:
            return self.end
        frac = (t - self.t_start) / (self.t_end - self.t_start)
        return self.start + (self.end - self.start) * frac


@dataclass(frozen=True)
class SimulationSection:
    """Output rate, blocks, duration, pacing."""

    sample_rate: float = param(10000.0, unit="Hz", lo=1.0, hi=1e6, doc="output sample rate")
    block_duration: float = param(0.05, unit="s", lo=1e-4, hi=10.0,
                                  doc="seconds per published block")
    duration: float = param(20.0, unit="s", lo=0.0, lo_open=True, doc="simulated time")
    settle_time: float = param(0.0, unit="s", lo=0.0,
                               doc="integrated before publishing (transient)")
    pacing: Literal["realtime", "fast"] = param(
        "realtime", doc="paced to the wall clock, or as fast as possible")
    speedup: float = param(1.0, lo=0.0, lo_open=True, hi=1e4,
                           doc="simulated s per wall s when realtime")
    joint_state_rate: float = param(50.0, unit="Hz", lo=0.0, hi=1000.0,
                                    doc="decimated JointState rate")
    lyapunov_period: float = param(0.0, unit="s", lo=0.0,
                                   doc="model Lyapunov update period (0: off)")
    lyapunov_duration: float = param(2.0, unit="s", lo=0.0, lo_open=True,
                                     doc="Benettin integration length")
    initial_state: list[float] | None = param(None, doc="state vector; default: the model's")


@dataclass(frozen=True)
class DiagnosticsSection:
    """Online diagnostics settings."""

    window: float = param(4.0, unit="s", lo=0.01, hi=3600.0, doc="sliding window length")
    update_period: float = param(1.0, unit="s", lo=0.01, hi=600.0,
                                 doc="simulated s between updates")
    channels: list[str] = param([], doc="channels analysed (default: the first x-y position pair)")
    poincare_shaft: str = param("",
                                doc="keyphasor shaft for stroboscopic sections (default: first)")
    section: Literal["auto", "stroboscopic", "hyperplane"] = param(
        "auto", doc="Poincaré section: stroboscopic at the keyphasor, a hyperplane, or auto "
                    "(stroboscopic when the spectrum has a line at the keyphasor frequency, "
                    "i.e. the motion is forced at it; a hyperplane for autonomous motion)")
    resolution: float = param(0.0, unit="Hz", lo=0.0, doc="spectral line spacing (0: 2/window, "
                              "about three averaged Hann segments)")
    lyapunov_every: int = param(5, lo=1, hi=1000, doc="updates between λ_max / 0-1 estimates "
                                "(the costliest analyses; in between the last estimate is "
                                "reported)")
    lyapunov_min_samples: int = param(2000, lo=100, doc="samples needed before a λ estimate")
    embedding_every: int = param(6, lo=1, hi=1000, doc="λ estimates between fresh choices of the "
                                 "delay embedding (AMI + false neighbours; re-chosen sooner when "
                                 "the dominant line moves by > 5 % or the decimation changes)")
    max_samples: int = param(20000, lo=256, hi=2_000_000, doc="window is decimated to at most this")


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file."""

    scenario: ScenarioInfo
    model: ModelSection
    speed: SpeedProfile = param(SpeedProfile())
    simulation: SimulationSection = param(SimulationSection())
    diagnostics: DiagnosticsSection = param(DiagnosticsSection())
    source: str = field(default="", compare=False, metadata={"internal": True})

    def model_params(self) -> Any:
        """The model's typed parameter dataclass (validated)."""
        cls = model_class(self.model.name)
        return build(cls.params_type, self.model.params, "model.params")

    def make_model(self) -> Any:
        """Instantiate the model with validated parameters."""
        return model_class(self.model.name)(self.model_params())


def load_scenario(path: str | Path, overrides: dict[str, Any] | None = None) -> Scenario:
    """Load and fully validate a scenario file (model params included); ConfigError otherwise."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read scenario file ({e.strerror})") from None
    return parse_scenario(text, str(p), overrides)


def parse_scenario(text: str, source: str = "<string>",
                   overrides: dict[str, Any] | None = None) -> Scenario:
    """Parse scenario YAML text (see :func:`load_scenario`)."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        loc = f" line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{source}:{loc} not valid YAML") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario must be a mapping with keys scenario, model, ...")
    for dotted, value in (overrides or {}).items():
        node = data
        *parents, last = dotted.split(".")
        for k in parents:
            node = node.setdefault(k, {})
        node[last] = value
    name = (data.get("model") or {}).get("name") if isinstance(data.get("model"), dict) else None
    if name is not None and name not in MODELS:
        raise ConfigError(f"model.name: unknown model {name!r} "
                          f"(allowed: {', '.join(sorted(MODELS))})")
    sc = build(Scenario, data, "")
    sc = dataclasses.replace(sc, source=source)
    sc.model_params()  # validate the model parameters now, before any node starts
    return sc
