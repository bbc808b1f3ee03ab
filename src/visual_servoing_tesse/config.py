"""params/*.yaml -> typed, validated parameter objects.

Each part of the stack declares its parameters as a dataclass whose field metadata
may carry bounds. ``from_mapping`` builds one from a dict (a YAML file, or the
node's private namespace from ``rospy.get_param('~')``), failing loudly on a
missing, unknown or out-of-range key so a typo never becomes a silent default.
"""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, Dict, Mapping, Optional, Type, TypeVar

import yaml

T = TypeVar("T")


def _params_dir() -> str:
    """The package's params/: beside src/ in the source tree (and the devel space, whose
    Python path leads to the sources); in a catkin install space the Python package is in
    <prefix>/lib/python3*/dist-packages/ and params/ in <prefix>/share/visual_servoing_tesse/."""
    here = os.path.dirname(os.path.abspath(__file__))
    beside = os.path.normpath(os.path.join(here, "..", "..", "params"))
    if os.path.isdir(beside):
        return beside
    prefix = os.path.normpath(os.path.join(here, "..", "..", "..", ".."))
    installed = os.path.join(prefix, "share", "visual_servoing_tesse", "params")
    return installed if os.path.isdir(installed) else beside   # (the error names `beside`)


#: Folder of the package's parameter files.
PARAMS_DIR = _params_dir()


class ConfigError(ValueError):
    """A parameter file or namespace is missing a key, has an unknown one, or an absurd value."""


def field(default: Any = dataclasses.MISSING, *, lo: Optional[float] = None,
          hi: Optional[float] = None, unit: str = "", doc: str = ""):
    """A dataclass field with optional inclusive bounds and a unit, checked by ``from_mapping``."""
    meta = {"lo": lo, "hi": hi, "unit": unit, "doc": doc}
    return dataclasses.field(default=default, metadata=meta)


def load_yaml(path: str) -> Dict[str, Any]:
    """A YAML file's top-level mapping; ConfigError naming the file when unreadable."""
    try:
        with open(path) as handle:
            data = yaml.safe_load(handle)
    except FileNotFoundError:
        raise ConfigError(f"parameter file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"parameter file {path} is not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"parameter file {path} must hold a mapping, not {type(data).__name__}")
    return data


def _coerce(name: str, value: Any, typ: Any, where: str) -> Any:
    """Convert ``value`` to the field's declared type (YAML gives ints for floats, etc.)."""
    tname = typ if isinstance(typ, str) else getattr(typ, "__name__", str(typ))
    try:
        if tname == "float":
            if isinstance(value, bool):
                raise TypeError
            out = float(value)
        elif tname == "int":
            if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
                raise TypeError
            return int(value)
        elif tname == "bool":
            if not isinstance(value, bool):
                raise TypeError
            return value
        elif tname == "str":
            if not isinstance(value, str):
                raise TypeError
            return value
        else:
            return value
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: '{name}' must be {tname}, got {value!r}") from None
    if not math.isfinite(out):
        raise ConfigError(f"{where}: '{name}' must be finite, got {value!r}")
    return out


def from_mapping(cls: Type[T], data: Mapping[str, Any], where: str = "params",
                 ignore: tuple = ()) -> T:
    """Build dataclass ``cls`` from ``data``.

    Every key of ``data`` must be a field (except those in ``ignore``), every field
    without a default must be present, and bounded fields must lie within bounds.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected a mapping of parameters, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields) - set(ignore))
    if unknown:
        hint = ", ".join(sorted(fields))
        raise ConfigError(f"{where}: unknown parameter(s) {unknown}; known: {hint}")
    values = {}
    for name, f in fields.items():
        if name in data:
            value = _coerce(name, data[name], f.type, where)
        elif f.default is not dataclasses.MISSING:
            value = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            value = f.default_factory()  # type: ignore[misc]
        else:
            raise ConfigError(f"{where}: missing required parameter '{name}'")
        lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
        unit = f.metadata.get("unit", "")
        if lo is not None and value < lo or hi is not None and value > hi:
            raise ConfigError(
                f"{where}: '{name}' = {value!r} {unit} is outside [{lo}, {hi}]".replace("  ", " "))
        values[name] = value
    return cls(**values)


def load_params(cls: Type[T], path: str, section: Optional[str] = None) -> T:
    """``cls`` from a YAML file (optionally one top-level section of it)."""
    data = load_yaml(path)
    where = path
    if section is not None:
        if section not in data:
            raise ConfigError(f"{path}: missing section '{section}'")
        data, where = data[section], f"{path}:{section}"
    return from_mapping(cls, data, where=where)
