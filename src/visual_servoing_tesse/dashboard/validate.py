"""Everything a page sends is checked here first: a bad request is a RequestError (-> 4xx).

Numbers must be finite and inside the parameter's dynamic_reconfigure bounds (ints must
be whole), keys must be teleop keys, plot series must name a published topic and a
numeric field of its message type.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Mapping

from visual_servoing_tesse.control.params import live_bounds
from visual_servoing_tesse.teleop import KEYS

NUMERIC_TYPES = {"float32", "float64", "int8", "int16", "int32", "int64", "uint8", "uint16",
                 "uint32", "uint64", "byte", "char", "bool"}
MAX_FIELDS = 200        # per message type offered to the page
MAX_DEPTH = 6


class RequestError(ValueError):
    """A request the page should not have sent: the server answers 4xx with this text."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


@dataclass(frozen=True)
class ParamSpec:
    name: str
    type: str        # "double" | "int"
    lo: float
    hi: float
    doc: str = ""
    group: str = ""


def param_specs(descriptions: Iterable[Mapping[str, Any]]) -> Dict[str, ParamSpec]:
    """dynamic_reconfigure's ``get_parameter_descriptions()`` -> the numeric params that may
    change while driving, bounded by the controller's typed params (the cfg gives
    dynamic_reconfigure no bounds, so that it never clamps; the robot's facts get no
    slider: the controller refuses to change them live)."""
    bounds = live_bounds()
    out = {}
    for d in descriptions:
        kind = d.get("type")
        if kind not in ("double", "int"):
            continue
        lo, hi = float(d["min"]), float(d["max"])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            if d["name"] not in bounds:
                continue
            lo, hi = bounds[d["name"]]
        out[d["name"]] = ParamSpec(d["name"], kind, lo, hi,
                                   str(d.get("description", "")), str(d.get("group", "")))
    return out


def require_object(body: Any) -> Mapping[str, Any]:
    if not isinstance(body, dict):
        raise RequestError("the request body must be a JSON object")
    return body


def validate_param(specs: Mapping[str, ParamSpec], body: Any):
    """``{"name": str, "value": number}`` -> (name, int or float) inside the bounds."""
    body = require_object(body)
    name, value = body.get("name"), body.get("value")
    if not isinstance(name, str) or name not in specs:
        raise RequestError(f"unknown parameter {name!r}" if isinstance(name, str)
                           else "name must be a string")
    spec = specs[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RequestError(f"{name}: value must be a number, got {str(value)[:40]!r}")
    try:
        value = float(value)
    except OverflowError:           # an int beyond any float (a 4000-digit number)
        raise RequestError(f"{name}: value must be finite") from None
    if not math.isfinite(value):
        raise RequestError(f"{name}: value must be finite")
    if not (spec.lo <= value <= spec.hi):
        raise RequestError(f"{name}: {value:g} is outside [{spec.lo:g}, {spec.hi:g}]")
    if spec.type == "int":
        if value != round(value):
            raise RequestError(f"{name}: an integer parameter, got {value:g}")
        return name, int(round(value))
    return name, value


def applied_value(name: str, asked, config: Mapping[str, Any]):
    """The value the controller took for ``name``, from dynamic_reconfigure's answer to
    setting it to ``asked`` (the whole configuration). The controller refuses a change by
    answering its old value, and says why in ``refused``: that is a RequestError (422)
    with the reason, not a success. (``refused`` is only the reason: it may still hold an
    earlier refusal when this value was taken.)"""
    got = config.get(name)
    if isinstance(got, (int, float)) and not isinstance(got, bool) and (
            got == asked or math.isclose(float(got), float(asked), rel_tol=1e-9, abs_tol=0.0)):
        return got
    why = str(config.get("refused") or "").strip()
    raise RequestError(f"the controller refused {name} = {asked:g} (kept {got!r})"
                       + (f": {why}" if why else ""), 422)


def validate_key(body: Any) -> str:
    """``{"key": name}`` -> a teleop key name."""
    key = require_object(body).get("key")
    if not isinstance(key, str) or key not in KEYS:
        raise RequestError(f"unknown key {key!r}; known: {sorted(KEYS)}")
    return key


def validate_action(body: Any, allowed: Iterable[str]) -> str:
    action = require_object(body).get("action")
    allowed = list(allowed)
    if not isinstance(action, str) or action not in allowed:
        raise RequestError(f"action must be one of {allowed}, got {action!r}")
    return action


def numeric_fields(msg_class, prefix: str = "", depth: int = 0) -> List[str]:
    """Paths ("drive/speed") of a ROS message class's numeric scalar fields."""
    out: List[str] = []
    if depth > MAX_DEPTH:
        return out
    for name, kind in zip(msg_class.__slots__, msg_class._slot_types):
        path = f"{prefix}{name}"
        if kind in NUMERIC_TYPES:
            out.append(path)
        elif "[" in kind or kind in ("string", "time", "duration"):
            continue   # arrays and strings are not plotted
        else:
            sub = getattr(msg_class(), name, None)
            if sub is not None and hasattr(sub, "__slots__") and hasattr(sub, "_slot_types"):
                out.extend(numeric_fields(type(sub), f"{path}/", depth + 1))
        if len(out) >= MAX_FIELDS:
            break
    return out[:MAX_FIELDS]


def validate_series(body: Any, topics: Mapping[str, List[str]]):
    """``{"topic": str, "field": str}`` -> (topic, field) of a published numeric field."""
    body = require_object(body)
    topic, field = body.get("topic"), body.get("field")
    if not isinstance(topic, str) or topic not in topics:
        raise RequestError(f"topic {topic!r} is not published (or has no numeric field)")
    if not isinstance(field, str) or field not in topics[topic]:
        raise RequestError(f"{topic} has no numeric field {field!r}")
    return topic, field


def read_field(msg, path: str) -> float:
    """The value of a field path ("pose/pose/position/x") as a float."""
    value = msg
    for part in path.split("/"):
        value = getattr(value, part)
    return float(value)
