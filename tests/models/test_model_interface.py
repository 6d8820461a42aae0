"""Every registered model offers the whole interface of rotor_twin.models.base, in one layout.

One test per claim, run over the registry: adding a model (one registry line) puts it under all
of them.
"""
from __future__ import annotations

import dataclasses
import importlib
import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from rotor_twin.models.base import QUANTITIES, DrivetrainModel
from rotor_twin.models.registry import MODELS, model_class
from rotor_twin.parameters import build

NAMES = sorted(MODELS)
LAYOUT = ("__init__.py", "params.py", "equations.py", "kernel.py", "model.py")


@cache
def _model(name: str) -> DrivetrainModel:
    cls = model_class(name)
    return cls(cls.params_type())


@pytest.mark.parametrize("name", NAMES)
def test_the_model_lives_in_its_own_package_of_the_common_layout(name):
    target = MODELS[name]
    module, _, cls_name = target.partition(":")
    assert module == f"rotor_twin.models.{name}", "register the package, named as the model"
    pkg = importlib.import_module(module)
    folder = Path(pkg.__file__).parent
    assert folder.name == name and Path(pkg.__file__).name == "__init__.py"
    missing = [f for f in LAYOUT if not (folder / f).is_file()]
    assert not missing, f"{name}: missing {missing}"
    assert cls_name in getattr(pkg, "__all__", ()), "the model class is the package's public face"
    assert model_class(name).name == name


@pytest.mark.parametrize("name", NAMES)
def test_nominal_parameters_load_through_the_scenario_schema(name):
    cls = model_class(name)
    assert build(cls.params_type, {}, "model.params") == cls.params_type()
    fields = dataclasses.fields(cls.params_type)
    assert fields and all("unit" in f.metadata and "doc" in f.metadata for f in fields)
    m = _model(name)
    assert np.isfinite(m.nominal_speed)


@pytest.mark.parametrize("name", NAMES)
def test_state_size_packing_and_equilibrium(name):
    m = _model(name)
    n = m.n_state
    assert isinstance(n, int) and n > 0
    for state in (m.initial_state(), m.equilibrium(), m.equilibrium(m.nominal_speed)):
        assert state.shape == (n,) and state.dtype == np.float64 and np.isfinite(state).all()
    p = m.packed()
    assert p.ndim == 1 and p.dtype == np.float64 and np.isfinite(p).all()
    p[:] = np.nan  # a copy: the model's own vector is untouched
    assert np.isfinite(m.packed()).all()


@pytest.mark.parametrize("name", NAMES)
def test_channels_shafts_and_strobe_channels_are_consistent(name):
    m = _model(name)
    names = [c.name for c in m.channels]
    assert len(set(names)) == len(names)
    assert all(c.quantity in QUANTITIES and c.unit for c in m.channels)
    for s in m.shafts:
        assert m.channels[m.channel_index(s.angle_channel)].quantity == "angle"
        assert m.channels[m.channel_index(s.speed_channel)].quantity == "speed"
    for c in m.strobe_channels:
        m.channel_index(c)
    json.dumps(m.describe())


@pytest.mark.parametrize("name", NAMES)
def test_advance_returns_a_finite_block_on_the_time_grid(name):
    m = _model(name)
    state = m.initial_state()
    before = state.copy()
    dt, n = 1e-4, 40
    blk = m.advance(state, 0.5, n, dt, m.nominal_speed, m.nominal_speed)
    assert blk.t.shape == (n,) and blk.y.shape == (n, len(m.channels))
    np.testing.assert_allclose(blk.t, 0.5 + dt * np.arange(1, n + 1), rtol=0, atol=1e-12)
    assert np.isfinite(blk.y).all() and np.isfinite(state).all()
    assert not np.array_equal(state, before), "advance updates the state in place"


@pytest.mark.parametrize("name", NAMES)
def test_the_stroboscopic_protocol_matches_advance(name):
    """The model's stroboscopic path gives the states that advance() gives period by period."""
    m = _model(name)
    speed = m.nominal_speed
    T = m.strobe_period(speed)
    assert np.isfinite(T) and T > 0
    start = m.initial_state()
    m.advance(start, 0.0, 1, 3 * T, speed, speed)  # leave the initial state first
    fast, slow = start.copy(), start.copy()
    got = m.stroboscopic(fast, speed, 3)
    ref = DrivetrainModel.stroboscopic(m, slow, speed, 3)
    assert got.shape == ref.shape == (3, m.n_state)
    np.testing.assert_array_equal(fast, got[-1])
    scale = np.maximum(np.abs(ref).max(axis=0), 1e-12)
    assert np.all(np.abs(got - ref) <= 1e-6 * scale), np.abs(got - ref) / scale
