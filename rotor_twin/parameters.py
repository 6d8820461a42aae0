"""Typed parameter fields with physical metadata, and their validation from plain mappings.

Model parameters are dataclasses whose fields carry metadata made by :func:`param`: the paper's
symbol, the SI unit, the allowed range and the source (equation or table). :func:`build` turns a
mapping into such a dataclass, checking unknown keys, types and ranges, so that a wrong value
fails with e.g. ``model.params.l2: must be > 0 (got -0.8) [m]``. This module sits below the
models (which declare their parameters with it) and the scenario schema (which loads them).
"""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import field
from typing import Any, Literal, get_args, get_origin

from rotor_twin.errors import ConfigError

__all__ = ["build", "param", "param_table"]

_MISSING = dataclasses.MISSING


def param(default: Any = _MISSING, *, unit: str = "", symbol: str = "", source: str = "",
          lo: float | None = None, hi: float | None = None, lo_open: bool = False,
          hi_open: bool = False, doc: str = "") -> Any:
    """A dataclass field with physical metadata (unit, paper symbol, source, allowed range)."""
    meta = {"unit": unit, "symbol": symbol, "source": source, "lo": lo, "hi": hi,
            "lo_open": lo_open, "hi_open": hi_open, "doc": doc}
    if isinstance(default, (list, dict)):
        def copy() -> Any:
            return type(default)(default)

        return field(default_factory=copy, metadata=meta)
    return field(default=default, metadata=meta)


def _range_text(m: dict[str, Any]) -> str:
    lo, hi = m.get("lo"), m.get("hi")
    parts = []
    if lo is not None:
        parts.append(f"{'>' if m.get('lo_open') else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if m.get('hi_open') else '<='} {hi:g}")
    return " and ".join(parts)


def _check_range(where: str, value: float, m: dict[str, Any]) -> None:
    lo, hi = m.get("lo"), m.get("hi")
    ok = math.isfinite(value)
    if lo is not None:
        ok &= value > lo if m.get("lo_open") else value >= lo
    if hi is not None:
        ok &= value < hi if m.get("hi_open") else value <= hi
    if not ok:
        unit = f" [{m['unit']}]" if m.get("unit") else ""
        rng = _range_text(m) or "finite"
        raise ConfigError(f"{where}: must be {rng} (got {value!r}){unit}")


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(where: str, value: Any, tp: Any, meta: dict[str, Any]) -> Any:
    origin = get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(where, value, a, meta)
            except ConfigError as e:
                errors.append(str(e))
        raise ConfigError(errors[0] if errors else f"{where}: invalid value {value!r}")
    if origin is Literal:
        allowed = get_args(tp)
        if value not in allowed:
            raise ConfigError(f"{where}: must be one of {', '.join(map(repr, allowed))} "
                              f"(got {value!r})")
        return value
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: must be a list (got {type(value).__name__})")
        args = get_args(tp)
        item_tp = args[0] if args else Any
        items = [_coerce(f"{where}[{i}]", v, item_tp, meta) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: must be a mapping (got {type(value).__name__})")
        return dict(value)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return build(tp, value, where)
    if tp is Any:
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: must be true or false (got {value!r})")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: must be a number (got {value!r})")
        value = float(value)
        _check_range(where, value, meta)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: must be an integer (got {value!r})")
        _check_range(where, float(value), meta)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: must be a string (got {value!r})")
        return value
    raise ConfigError(f"{where}: unsupported type {_type_name(tp)}")


def build(cls: type, data: Any, where: str) -> Any:
    """Build dataclass ``cls`` from mapping ``data``; ``where`` is the key path for messages."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: must be a mapping (got {type(data).__name__})")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)
              if f.init and not f.metadata.get("internal")}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        key = f"{where}.{unknown[0]}" if where else unknown[0]
        raise ConfigError(f"{key}: unknown key (allowed: {', '.join(fields)})")
    kwargs = {}
    for name, f in fields.items():
        key = f"{where}.{name}" if where else name
        if name in data:
            kwargs[name] = _coerce(key, data[name], hints[name], dict(f.metadata))
        elif f.default is _MISSING and f.default_factory is _MISSING:
            raise ConfigError(f"{key}: missing required key")
    try:
        obj = cls(**kwargs)
    except (ValueError, TypeError) as e:
        raise ConfigError(f"{where}: {e}") from None
    check = getattr(obj, "validate", None)
    if callable(check):
        try:
            check()
        except ValueError as e:
            raise ConfigError(f"{where}.{e}" if where else str(e)) from None
    return obj


def param_table(cls: type) -> list[dict[str, Any]]:
    """Rows (name, symbol, default, unit, source, range) for docs and report headers."""
    rows = []
    for f in dataclasses.fields(cls):
        m = f.metadata
        default = f.default if f.default is not _MISSING else (
            f.default_factory() if f.default_factory is not _MISSING else None)
        rows.append({"name": f.name, "symbol": m.get("symbol", ""), "default": default,
                     "unit": m.get("unit", ""), "source": m.get("source", ""),
                     "range": _range_text(dict(m)), "doc": m.get("doc", "")})
    return rows
