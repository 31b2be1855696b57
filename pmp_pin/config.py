"""YAML task files: schema, validation and clear errors (the run contract).

A config is read with ``yaml.safe_load`` only, merged with ``--set`` overrides, and validated by
pydantic models with ``extra="forbid"``. Every problem becomes a :class:`~pmp_pin.errors.ConfigError`
naming the file, the dotted key path, what is wrong and the bad value (and close names for unknown
keys). Paths inside a config (``robot.urdf``, ``robot.srdf``, ``robot.package_dirs``) are relative to
the config file. See ``docs/config.md`` for every key and its default.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from .errors import ConfigError, suggestion


class _AtKey(ValueError):
    """A model validator's error about one of the model's keys (``key``), not the whole section."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key


def _not_bool(value: Any) -> Any:
    """Refuse YAML booleans where a number is expected (pydantic would read ``true`` as 1)."""
    if isinstance(value, bool):
        raise ValueError(f"must be a number, got {_yaml_scalar(value)}")
    return value


_Number = BeforeValidator(_not_bool)
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), _Number]
NonNegativeFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), _Number]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False), _Number]
Axis = Literal["x", "y", "z"]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class RobotSpec(_Spec):
    """``robot:`` the model, its end-effector and its start posture."""

    urdf: str | None = None
    example_robot_data: str | None = None
    srdf: str | None = None
    reference_posture: str | None = None
    package_dirs: list[str] = []
    end_effector: str
    floating_base: bool | None = None
    locked_joints: list[str] = []
    posture: dict[str, FiniteFloat] = {}
    task_axes: list[Axis] = ["x", "y", "z"]

    @model_validator(mode="after")
    def _one_source(self):
        if (self.urdf is None) == (self.example_robot_data is None):
            raise ValueError("give exactly one of 'urdf' and 'example_robot_data'")
        if self.srdf is not None and self.urdf is None:
            raise _AtKey("srdf", "'srdf' goes with 'urdf' (example-robot-data models bring theirs)")
        return self

    @field_validator("task_axes")
    @classmethod
    def _distinct_axes(cls, value: list[str]) -> list[str]:
        if not value:
            raise ValueError("needs at least one axis of x, y, z, got []")
        if len(set(value)) != len(value):
            raise ValueError(f"must be distinct axes of x, y, z, got {value}")
        return value


class SupportSpec(_Spec):
    """``support:`` the balance constraint (omit for no CoM field)."""

    com_interval: tuple[FiniteFloat, FiniteFloat] | None = None
    com_frame: str | None = None
    feet: list[str] = []
    foot_polygon: list[tuple[FiniteFloat, FiniteFloat]] | None = None
    margin: NonNegativeFloat = 0.0

    @model_validator(mode="after")
    def _consistent(self):
        if self.com_interval is not None and not self.com_interval[0] < self.com_interval[1]:
            raise _AtKey(
                "com_interval",
                f"must be [lower, upper] with lower < upper, got {list(self.com_interval)}",
            )
        if self.foot_polygon is not None and len(self.foot_polygon) < 3:
            raise _AtKey(
                "foot_polygon",
                f"needs at least 3 points [x, y], got {len(self.foot_polygon)}",
            )
        if self.foot_polygon is not None and not self.feet:
            raise _AtKey("foot_polygon", "needs 'feet' (the frames it is given in)")
        if len(set(self.feet)) != len(self.feet):
            raise _AtKey("feet", f"must be distinct frames, got {self.feet}")
        return self


class OrientationSpec(_Spec):
    """``task.orientation:`` an optional hand orientation target (off by default)."""

    rpy_deg: tuple[FiniteFloat, FiniteFloat, FiniteFloat] | None = None
    relative: bool = True
    stiffness: PositiveFloat = 200.0


class TaskSpec(_Spec):
    """``task:`` where the end-effector goes, how fast, with which load."""

    offset: list[FiniteFloat] | None = None
    target: list[FiniteFloat] | None = None
    duration: PositiveFloat = 1.0
    load: NonNegativeFloat = 0.0
    settle: NonNegativeFloat = 0.0
    tolerance: PositiveFloat = 1.0e-3
    orientation: OrientationSpec | None = None

    @model_validator(mode="after")
    def _one_goal(self):
        if (self.offset is None) == (self.target is None):
            raise ValueError("give exactly one of 'offset' (relative to the start) and 'target'")
        return self


class FocalSpec(_Spec):
    """``fields.focal``."""

    stiffness: PositiveFloat = 2000.0
    max_force: PositiveFloat | None = 100.0


class ComSpec(_Spec):
    """``fields.com``."""

    gain: PositiveFloat = 400.0
    sharpness: PositiveFloat = 50.0


class RomSpec(_Spec):
    """``fields.rom``."""

    enabled: bool = True
    gain: PositiveFloat = 300.0
    sharpness: PositiveFloat = 50.0


class FeetSpec(_Spec):
    """``fields.feet``."""

    stiffness: PositiveFloat = 3.0e5
    rotational_stiffness: PositiveFloat = 3.0e4


class FieldsSpec(_Spec):
    """``fields:`` gains of each field (the paper's defaults where it has them)."""

    focal: FocalSpec = FocalSpec()
    com: ComSpec = ComSpec()
    rom: RomSpec = RomSpec()
    feet: FeetSpec = FeetSpec()


class IntegratorSpec(_Spec):
    """``integrator:`` method and step (default: the fast linearly-implicit method)."""

    method: str = "implicit"
    dt: PositiveFloat | None = None
    record_dt: PositiveFloat | None = None

    @field_validator("method")
    @classmethod
    def _known(cls, value: str) -> str:
        from .integrator import METHODS

        if value not in METHODS:
            raise ValueError(
                f"unknown integrator {value!r}{suggestion(value, METHODS)}; "
                f"use one of {', '.join(METHODS)}"
            )
        return value


class AdaptationSpec(_Spec):
    """``adaptation:`` gradient descent of the compliance on the peak torque."""

    steps: Annotated[int, Field(ge=1, le=1000)] = 15
    groups: dict[str, list[str]] | None = None
    step_size: PositiveFloat = 0.5
    temperature: PositiveFloat = 0.02
    gradient: Literal["central", "forward"] = "forward"
    workers: Annotated[int, Field(ge=1, le=64)] | None = None
    min_compliance: PositiveFloat = 1.0e-5
    dt: PositiveFloat | None = None


class VariantSpec(BaseModel):
    """One entry of ``variants:``: a name and overrides of any other key."""

    model_config = ConfigDict(extra="allow", frozen=True)
    name: str

    @field_validator("name")
    @classmethod
    def _safe(cls, value: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", value) or value in (".", ".."):
            raise ValueError(
                f"must be letters, digits, '_', '-' or '.' (it names a folder), got {value!r}"
            )
        return value


class RunSpec(_Spec):
    """The whole config file."""

    name: str | None = None
    description: str | None = None
    robot: RobotSpec
    support: SupportSpec | None = None
    task: TaskSpec
    fields: FieldsSpec = FieldsSpec()
    compliance: list[NonNegativeFloat] | dict[str, NonNegativeFloat] | None = None
    base_compliance: NonNegativeFloat | list[NonNegativeFloat] = 1.0
    integrator: IntegratorSpec = IntegratorSpec()
    adaptation: AdaptationSpec | None = None
    variants: list[VariantSpec] | None = None
    sweep: SweepSpec | None = None  # pmp_pin/sweeps/spec.py (``pmp-pin sweep``)

    @field_validator("name")
    @classmethod
    def _safe_name(cls, value: str | None) -> str | None:
        if value is not None and (
            not re.fullmatch(r"[A-Za-z0-9_.-]+", value) or value in (".", "..")
        ):
            raise ValueError(
                f"must be letters, digits, '_', '-' or '.' (it names a folder), got {value!r}"
            )
        return value

    @field_validator("base_compliance")
    @classmethod
    def _base_size(cls, value):
        if isinstance(value, list) and len(value) != 6:
            raise ValueError(
                "needs one value or 6 (base translation x y z, rotation x y z), "
                f"got {len(value)}: {value}"
            )
        return value

    @field_validator("variants")
    @classmethod
    def _unique(cls, value):
        if value is not None:
            names = [v.name for v in value]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"variant names must be unique, repeated: {', '.join(dup)}")
            if not value:
                raise ValueError("is empty: list at least one variant or remove 'variants'")
        return value


# ---------------------------------------------------------------------- loading
@dataclass
class Config:
    """A validated config.

    Attributes:
        spec: The validated content.
        raw: The content as plain data (overrides applied), as written to ``config.yaml``.
        path: The file it came from (None for a config built in code).
        base_dir: Directory that relative paths are resolved against.
    """

    spec: RunSpec
    raw: dict
    path: Path | None = None
    base_dir: Path = field(default_factory=Path.cwd)

    @property
    def name(self) -> str:
        """The run's name: ``name:`` or the file's stem."""
        if self.spec.name:
            return self.spec.name
        return self.path.stem if self.path is not None else "run"

    @property
    def file_label(self) -> str:
        """How error messages name this config."""
        return str(self.path) if self.path is not None else "<config>"

    def resolve(self, value: str) -> Path:
        """A path of the config, relative to its folder."""
        path = Path(value).expanduser()
        return path if path.is_absolute() else (self.base_dir / path).resolve()

    @property
    def variant_names(self) -> list[str]:
        """Names of the variants (empty for a single run)."""
        return [v.name for v in self.spec.variants or []]

    def variant(self, name: str) -> Config:
        """The config of one variant: the base merged with the variant's overrides."""
        names = self.variant_names
        if name not in names:
            raise ConfigError(
                f"no variant {name!r}{suggestion(name, names)}",
                key="variants",
                file=self.file_label,
            )
        index = names.index(name)
        overrides = dict(self.raw["variants"][index])
        overrides.pop("name")
        base = {k: v for k, v in self.raw.items() if k != "variants"}
        merged = deep_merge(base, overrides)
        merged["name"] = f"{self.name}_{name}" if "name" not in overrides else merged["name"]
        return from_dict(
            merged, path=self.path, base_dir=self.base_dir, prefix=f"variants[{index}]"
        )

    def resolved(self) -> dict:
        """The config's data with every default filled in and file paths made absolute.

        This is what a run folder's ``config.yaml`` holds: loading it from anywhere reproduces the
        run (``robot.urdf``, ``robot.srdf`` and ``robot.package_dirs`` no longer depend on the
        original file's folder).
        """
        data = self.spec.model_dump(mode="json", exclude_none=False)
        robot = data["robot"]
        for key in ("urdf", "srdf"):
            if robot.get(key):
                robot[key] = str(self.resolve(robot[key]))
        robot["package_dirs"] = [str(self.resolve(d)) for d in robot.get("package_dirs", [])]
        if self.spec.variants:
            data["variants"] = copy.deepcopy(self.raw["variants"])
        if self.spec.sweep is None:
            data.pop("sweep", None)
        else:
            data["sweep"] = copy.deepcopy(self.raw["sweep"])
        return data

    def dump(self) -> str:
        """The resolved config as YAML (what ``config.yaml`` of a run holds)."""
        return yaml.safe_dump(self.resolved(), sort_keys=False, default_flow_style=None)


def deep_merge(base: dict, overrides: dict) -> dict:
    """``base`` with ``overrides`` merged in (mappings recursively, everything else replaced)."""
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def parse_override(text: str) -> tuple[list[str], Any]:
    """Parse ``key.path=value`` (the value is YAML: numbers, lists, mappings work).

    Raises:
        ConfigError: when there is no ``=`` or the key path is empty.
    """
    if "=" not in text:
        raise ConfigError(f"needs key.path=value, got {text!r}", key="--set")
    key, value = text.split("=", 1)
    parts = [p for p in key.strip().split(".")]
    if not key.strip() or any(not p for p in parts):
        raise ConfigError(f"needs key.path=value, got {text!r}", key="--set")
    try:
        parsed = yaml.safe_load(value) if value.strip() else None
    except yaml.YAMLError as exc:
        raise ConfigError(
            f"value {value!r} is not valid YAML ({_yaml_problem(exc)})", key=key.strip()
        ) from exc
    return parts, parsed


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """Apply ``--set`` overrides to raw config data."""
    out = copy.deepcopy(raw)
    for text in overrides:
        parts, value = parse_override(text)
        node = out
        for i, part in enumerate(parts[:-1]):
            if part not in node or node[part] is None:
                node[part] = {}
            if not isinstance(node[part], dict):
                raise ConfigError(
                    f"cannot set {'.'.join(parts)}: {'.'.join(parts[: i + 1])} is not a mapping",
                    key=".".join(parts),
                )
            node = node[part]
        node[parts[-1]] = value
    return out


def load_config(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Read and validate a config file.

    Args:
        path: The YAML file.
        overrides: ``key.path=value`` strings applied before validation.

    Returns:
        The validated config (each variant is validated too).

    Raises:
        ConfigError: naming the file and key for any problem.
    """
    path = Path(path)
    label = str(path)
    if not path.is_file():
        raise ConfigError(
            "config file not found" if not path.exists() else "not a file", file=label
        )
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read: {exc}", file=label) from exc
    raw = read_yaml(text, label)
    if raw is None:
        raise ConfigError("the file is empty (no keys)", key=TOP, file=label)
    if not isinstance(raw, dict):
        raise ConfigError(
            f"the file must hold a mapping of keys (robot:, task:, ...), got {_kind(raw)}",
            key=TOP,
            file=label,
        )
    try:
        raw = apply_overrides(raw, list(overrides))
    except ConfigError as exc:
        raise exc.at(file=label) from None
    config = from_dict(raw, path=path, base_dir=path.resolve().parent)
    for name in config.variant_names:
        config.variant(name)  # validate every variant up front
    return config


def from_dict(
    raw: dict, *, path: Path | None = None, base_dir: Path | None = None, prefix: str = ""
) -> Config:
    """Validate config data given as a mapping.

    Args:
        raw: The data.
        path: The file it came from (for messages).
        base_dir: Directory for relative paths (default: the file's folder or the cwd).
        prefix: Key path prefix for messages (a variant's ``variants[i]``).

    Raises:
        ConfigError: naming the key for any problem.
    """
    label = str(path) if path is not None else "<config>"
    _check_numbers(raw, label, prefix)
    try:
        spec = RunSpec.model_validate(raw)
    except ValidationError as exc:
        raise _translate(exc, raw, label, prefix) from None
    base = base_dir or (path.resolve().parent if path is not None else Path.cwd())
    return Config(spec=spec, raw=copy.deepcopy(raw), path=path, base_dir=base)


# ---------------------------------------------------------------------- YAML
TOP = "<top>"
"""Key path of the whole document in messages (an empty file, a list instead of a mapping...)."""


def read_yaml(text: str, label: str) -> Any:
    """Parse YAML safely, refusing duplicate keys, with errors naming the key path.

    ``yaml.safe_load`` keeps the last of two equal keys without a word; a config with ``task:``
    twice would silently lose the first. The text is first walked as parser events, which locates
    a syntax error inside the key path it interrupts and finds duplicate keys, then loaded.

    Raises:
        ConfigError: for a syntax error or a duplicate key, naming the key path and the line.
    """
    _walk_events(text, label)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:  # pragma: no cover - the event walk reports syntax first
        raise ConfigError(f"YAML error: {_yaml_problem(exc)}", key=TOP, file=label) from exc


class _Node:
    """A mapping or sequence being parsed: its current key or index and the keys seen."""

    def __init__(self, kind: str):
        self.kind = kind
        self.key: Any = None
        self.index = -1
        self.expect_key = True
        self.seen: dict[str, int] = {}


def _path_of(stack: list[_Node], inner: bool = False) -> str:
    """The key path of the parser's position; ``inner`` keeps the innermost key/index."""
    loc: list = []
    for i, node in enumerate(stack):
        keep = inner or i < len(stack) - 1  # the innermost key only while its value is parsed
        if node.kind == "map" and node.key is not None and (keep or not node.expect_key):
            loc.append(str(node.key))
        elif node.kind == "seq" and node.index >= 0 and keep:
            loc.append(node.index)
    return _key("", tuple(loc)) if loc else TOP


def _walk_events(text: str, label: str) -> None:
    stack: list[_Node] = []
    node_events = (
        yaml.ScalarEvent,
        yaml.AliasEvent,
        yaml.MappingStartEvent,
        yaml.SequenceStartEvent,
    )
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, node_events) and stack:
                top = stack[-1]
                if top.kind == "seq":
                    top.index += 1
                elif top.expect_key:
                    top.expect_key = False
                    if isinstance(event, yaml.ScalarEvent):
                        key, line = event.value, event.start_mark.line + 1
                        top.key = key
                        if key in top.seen and key != "<<":
                            raise ConfigError(
                                f"duplicate key {key!r} (lines {top.seen[key]} and {line}): "
                                "YAML would keep only the last one",
                                key=_path_of(stack, inner=True),
                                file=label,
                            )
                        top.seen[key] = line
                        continue
                else:
                    top.expect_key = True
            if isinstance(event, yaml.MappingStartEvent):
                stack.append(_Node("map"))
            elif isinstance(event, yaml.SequenceStartEvent):
                stack.append(_Node("seq"))
            elif isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                stack.pop()
    except yaml.YAMLError as exc:
        raise ConfigError(
            f"YAML syntax error: {_yaml_problem(exc)}", key=_path_of(stack), file=label
        ) from exc


# ---------------------------------------------------------------------- messages
def _kind(value: Any) -> str:
    """``a list [1, 2]``: the YAML kind of a value and the value, for messages."""
    if value is None:
        return "nothing (null)"
    kinds = {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}
    kind = next((k for t, k in kinds.items() if isinstance(value, t)), None)
    if kind is None:
        kind = "a number" if isinstance(value, int | float) else f"a {type(value).__name__}"
    return f"{kind} {_show(value)}"


def _yaml_scalar(value: Any) -> str:
    """A value as YAML writes it (``true``, ``null``) for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return _show(value)


def _yaml_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return problem


def _check_numbers(node: Any, label: str, prefix: str, path: tuple = ()) -> None:
    """Refuse NaN and infinities anywhere (YAML's ``.nan``/``.inf``), naming the key."""
    if isinstance(node, float) and not math.isfinite(node):
        raise ConfigError(
            f"must be a finite number, got {node}", key=_key(prefix, path), file=label
        )
    if isinstance(node, dict):
        for k, v in node.items():
            _check_numbers(v, label, prefix, (*path, k))
    elif isinstance(node, list | tuple):
        for i, v in enumerate(node):
            _check_numbers(v, label, prefix, (*path, i))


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
    "support.margin": " m",
    "integrator.dt": " s",
    "integrator.record_dt": " s",
    "fields.focal.stiffness": " N/m",
    "fields.focal.max_force": " N",
    "fields.com.gain": " N",
    "fields.rom.gain": " N m",
    "fields.feet.stiffness": " N/m",
    "fields.feet.rotational_stiffness": " N m/rad",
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
    errors = exc.errors(include_url=False)
    for e in errors:
        e["clean"] = _clean_loc(e["loc"], raw, missing=e["type"] == "missing")
    # Prefer unknown keys, then the most specific error (longest location); a union reports
    # one error per branch.
    errors.sort(key=lambda e: (e["type"] != "extra_forbidden", -len(e["clean"])))
    err = errors[0]
    loc = err["clean"]
    kind = err["type"]
    value = err.get("input")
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
        wanted = len(given) + sum(
            1 for e in errors if e["type"] == "missing" and e["clean"][:-1] == loc[:-1]
        )
        return ConfigError(
            f"needs {wanted} values, got {len(given)}: {_show(given)}",
            key=_key(prefix, loc[:-1]),
            file=label,
        )
    if kind == "missing":
        needs = _SECTION_NEEDS.get(loc)
        what = f"missing required section (it needs {needs})" if needs else "missing required key"
        return ConfigError(what, key=key, file=label)
    if kind in ("too_long", "too_short"):
        wanted = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        word = "at most" if kind == "too_long" and "min_length" not in ctx else ""
        return ConfigError(
            f"needs {word + ' ' if word else ''}{wanted} values, got {len(value)}: {_show(value)}",
            key=key,
            file=label,
        )
    if kind in ("model_type", "model_attributes_type") and value is None:
        needs = _SECTION_NEEDS.get(loc)
        known = ", ".join(_known_keys((*loc, "?")))
        return ConfigError(
            "the section is empty: it needs " + (needs if needs else f"its keys ({known})"),
            key=key,
            file=label,
        )
    if kind in _TYPES:
        wanted = [_TYPES[kind]]
        for e in errors[1:]:  # the other branches of a union at the same key
            other = _TYPES.get(e["type"])
            if e["clean"] == loc and other and other not in wanted:
                wanted.append(other)
        return ConfigError(
            f"must be {' or '.join(wanted)}, got {_kind(value)}", key=key, file=label
        )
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


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


from .sweeps.spec import SweepSpec  # noqa: E402  (it builds on the models above)

RunSpec.model_rebuild()
