"""Config errors in YAML words: pydantic's validation errors become one :class:`ConfigError`.

:func:`_translate` picks the error that says most (an unknown key first, then the deepest key) and
words it for the file's author: the dotted key path (``task.effectors[1].duration``), what was
expected in YAML terms (``a number``, ``true or false``), the bound with its unit, close names for
an unknown key. Part of :mod:`pmp_pin.config`.
"""

from __future__ import annotations

import re
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import ConfigError, suggestion
from .schema_types import AtKey, show, yaml_scalar

_AtKey = AtKey
_show = show
_yaml_scalar = yaml_scalar


def _kind(value: Any) -> str:
    """``a list [1, 2]``: the YAML kind of a value and the value, for messages."""
    if value is None:
        return "nothing (null)"
    kinds = {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}
    kind = next((k for t, k in kinds.items() if isinstance(value, t)), None)
    if kind is None:
        kind = "a number" if isinstance(value, int | float) else f"a {type(value).__name__}"
    return f"{kind} {_show(value)}"


def _key(prefix: str, loc: tuple) -> str:
    parts = [prefix] if prefix else []
    for item in loc:
        if isinstance(item, int):
            if parts:
                parts[-1] += f"[{item}]"
            else:
                parts.append(f"[{item}]")
        else:
            parts.append(str(item))
    return ".".join(parts) or "<top>"


def _known_keys(loc: tuple) -> list[str]:
    from .config import RunSpec

    model: Any = RunSpec
    for item in loc[:-1]:
        if isinstance(item, int):
            continue
        fld = getattr(model, "model_fields", {}).get(item)
        if fld is None:
            return []
        model = _model_of(fld.annotation)
        if model is None:
            return []
    return list(getattr(model, "model_fields", {}))


def _model_of(annotation) -> Any:
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


_TYPES = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "a whole number",
    "int_parsing": "a whole number",
    "int_from_float": "a whole number",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "tuple_type": "a list",
    "dict_type": "a mapping (key: value)",
    "model_type": "a mapping of keys",
    "model_attributes_type": "a mapping of keys",
}
"""What a pydantic type error expected, in YAML words."""

_BOUNDS = {
    "greater_than": ">",
    "greater_than_equal": ">=",
    "less_than": "<",
    "less_than_equal": "<=",
}

_UNITS = {
    "task.duration": " s",
    "task.settle": " s",
    "task.load": " kg",
    "task.tolerance": " m",
    "task.orientation.stiffness": " N m/rad",
    "task.sequence.duration": " s",
    "task.sequence.hold": " s",
    "task.effectors.duration": " s",
    "task.effectors.orientation.stiffness": " N m/rad",
    "task.effectors.sequence.duration": " s",
    "task.effectors.sequence.hold": " s",
    "task.gaze.stiffness": " N m",
    "support.margin": " m",
    "integrator.dt": " s",
    "integrator.record_dt": " s",
    "fields.focal.stiffness": " N/m",
    "fields.focal.max_force": " N",
    "fields.com.gain": " N",
    "fields.rom.gain": " N m",
    "fields.feet.stiffness": " N/m",
    "fields.feet.rotational_stiffness": " N m/rad",
    "execution.dt": " s",
    "execution.hold": " s",
    "execution.settle": " s",
    "execution.kp": " N m/rad",
    "execution.kd": " N m s/rad",
    "execution.foot_mass": " kg",
    "execution.fall_tilt_deg": " deg",
    "fields.self_collision.distance": " m",
    "fields.self_collision.gain": " N",
    "fields.obstacles.distance": " m",
    "fields.obstacles.gain": " N",
    "obstacles.size": " m",
}
"""Units of the bounded keys, for the messages of out-of-range values."""

_SECTION_NEEDS = {
    ("robot",): "end_effector and one of urdf, example_robot_data",
    ("task",): "offset or target, and duration",
}
"""What the required sections must hold, for the message of an empty or missing one."""


def _clean_loc(loc: tuple, raw: Any, missing: bool = False) -> tuple:
    """The location of an error as keys of the data, without pydantic's union-branch labels.

    A union reports its branches as labels (``list[constrained-float]``, ``constrained-float``)
    inside the location; only the items that are keys or indices of the data are kept (and the
    last one of a ``missing`` error, which by definition is not in the data).
    """
    out = []
    node = raw
    for i, item in enumerate(loc):
        in_map = isinstance(node, dict) and item in node
        in_list = isinstance(node, list | tuple) and isinstance(item, int) and item < len(node)
        if in_map or in_list:
            node = node[item]
        elif not (missing and i == len(loc) - 1):
            continue
        out.append(item)
    return tuple(out)


def _value_at(raw: Any, loc: tuple) -> Any:
    node = raw
    for item in loc:
        node = node[item]
    return node


def _translate(exc: ValidationError, raw: dict, label: str, prefix: str) -> ConfigError:
    errors: list[dict[str, Any]] = [dict(e) for e in exc.errors(include_url=False)]
    for e in errors:
        e["clean"] = _clean_loc(e["loc"], raw, missing=e["type"] == "missing")
    # Prefer unknown keys, then the most specific error (longest location); a union reports
    # one error per branch.
    errors.sort(key=lambda e: (e["type"] != "extra_forbidden", -len(e["clean"])))
    err = errors[0]
    loc = err["clean"]
    kind = err["type"]
    value: Any = err.get("input")
    ctx = err.get("ctx") or {}
    key = _key(prefix, loc)
    if kind == "extra_forbidden":
        name = str(loc[-1])
        known = _known_keys(loc)
        hint = suggestion(name, known) if known else ""
        listing = f"; known keys: {', '.join(known)}" if known and not hint else ""
        return ConfigError(f"unknown key {name!r}{hint}{listing}", key=key, file=label)
    if kind == "missing" and loc and isinstance(loc[-1], int):  # a fixed-size list too short
        given = _value_at(raw, loc[:-1])
        count = len(given) + sum(
            1 for e in errors if e["type"] == "missing" and e["clean"][:-1] == loc[:-1]
        )
        return ConfigError(
            f"needs {count} values, got {len(given)}: {_show(given)}",
            key=_key(prefix, loc[:-1]),
            file=label,
        )
    if kind == "missing":
        needs = _SECTION_NEEDS.get(loc)
        what = f"missing required section (it needs {needs})" if needs else "missing required key"
        return ConfigError(what, key=key, file=label)
    if kind in ("too_long", "too_short"):
        length = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        word = "at most" if kind == "too_long" and "min_length" not in ctx else ""
        return ConfigError(
            f"needs {word + ' ' if word else ''}{length} values, got {len(value)}: {_show(value)}",
            key=key,
            file=label,
        )
    if kind in ("model_type", "model_attributes_type") and value is None:
        needs = _SECTION_NEEDS.get(loc)
        keys = ", ".join(_known_keys((*loc, "?")))
        return ConfigError(
            "the section is empty: it needs " + (needs if needs else f"its keys ({keys})"),
            key=key,
            file=label,
        )
    if kind in _TYPES:
        types = [_TYPES[kind]]
        for e in errors[1:]:  # the other branches of a union at the same key
            other = _TYPES.get(e["type"])
            if e["clean"] == loc and other and other not in types:
                types.append(other)
        return ConfigError(f"must be {' or '.join(types)}, got {_kind(value)}", key=key, file=label)
    if kind in _BOUNDS:
        bound = next(iter(ctx.values()))
        unit = _UNITS.get(".".join(str(x) for x in loc if not isinstance(x, int)), "")
        return ConfigError(
            f"must be {_BOUNDS[kind]} {bound:g}{unit}, got {_show(value)}", key=key, file=label
        )
    if kind == "finite_number":
        return ConfigError(f"must be a finite number, got {_show(value)}", key=key, file=label)
    if kind == "literal_error":
        options = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        hint = suggestion(str(value), options) if isinstance(value, str) else ""
        return ConfigError(
            f"must be one of {', '.join(options)}, got {_show(value)}{hint}", key=key, file=label
        )
    if kind == "invalid_key":  # a YAML key that is a number or null (the key is the input)
        parent = loc[:-1] if loc and loc[-1] == value else loc
        return ConfigError(
            f"keys must be names (strings), got {_yaml_scalar(value)}",
            key=_key(prefix, (*parent, str(value))),
            file=label,
        )
    if kind == "value_error" and isinstance(ctx.get("error"), _AtKey):
        return ConfigError(
            str(ctx["error"]), key=_key(prefix, (*loc, ctx["error"].key)), file=label
        )
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    elif msg.startswith("Assertion failed, "):
        msg = msg[len("Assertion failed, ") :]
    else:
        msg = msg[0].lower() + msg[1:]
        msg = f"{msg}, got {_show(value)}"
    return ConfigError(msg, key=key, file=label)
