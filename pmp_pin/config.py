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
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .errors import ConfigError, suggestion

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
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
            raise ValueError("'srdf' goes with 'urdf' (example-robot-data models bring theirs)")
        if len(set(self.task_axes)) != len(self.task_axes) or not self.task_axes:
            raise ValueError(f"task_axes must be distinct axes, got {self.task_axes}")
        return self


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
            raise ValueError(
                f"com_interval must be [lower, upper] with lower < upper, "
                f"got {list(self.com_interval)}"
            )
        if self.foot_polygon is not None and len(self.foot_polygon) < 3:
            raise ValueError("foot_polygon needs at least 3 points")
        if self.foot_polygon is not None and not self.feet:
            raise ValueError("foot_polygon needs 'feet' (the frames it is given in)")
        if len(set(self.feet)) != len(self.feet):
            raise ValueError(f"feet must be distinct frames, got {self.feet}")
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

    stiffness: PositiveFloat = 2.0e4
    rotational_stiffness: PositiveFloat = 2.0e3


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


class VariantSpec(BaseModel):
    """One entry of ``variants:``: a name and overrides of any other key."""

    model_config = ConfigDict(extra="allow", frozen=True)
    name: str

    @field_validator("name")
    @classmethod
    def _safe(cls, value: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", value) or value in (".", ".."):
            raise ValueError(
                f"variant name must be letters, digits, '_', '-' or '.', got {value!r}"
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

    @field_validator("name")
    @classmethod
    def _safe_name(cls, value: str | None) -> str | None:
        if value is not None and not re.fullmatch(r"[A-Za-z0-9_.-]+", value):
            raise ValueError(f"name must be letters, digits, '_', '-' or '.', got {value!r}")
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
                raise ValueError("variants is empty")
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
        raise ConfigError(f"--set needs key.path=value, got {text!r}", key="--set")
    key, value = text.split("=", 1)
    parts = [p for p in key.strip().split(".")]
    if not key.strip() or any(not p for p in parts):
        raise ConfigError(f"--set needs key.path=value, got {text!r}", key="--set")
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
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"YAML syntax error: {_yaml_problem(exc)}", file=label) from exc
    if raw is None:
        raise ConfigError("the file is empty", file=label)
    if not isinstance(raw, dict):
        raise ConfigError(
            f"the file must hold a mapping of keys, got a {type(raw).__name__}", file=label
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


# ---------------------------------------------------------------------- messages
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


def _clean_loc(loc: tuple) -> tuple:
    """Drop pydantic's union-branch labels (``list[...]``, ``dict[...]``) from a location."""
    return tuple(
        x for x in loc if not (isinstance(x, str) and ("[" in x or x.startswith("function")))
    )


def _translate(exc: ValidationError, raw: dict, label: str, prefix: str) -> ConfigError:
    errors = exc.errors(include_url=False)
    # Prefer the most specific error (longest location); unions report one error per branch.
    errors.sort(key=lambda e: (e["type"] != "extra_forbidden", -len(_clean_loc(e["loc"]))))
    err = errors[0]
    loc = _clean_loc(err["loc"])
    key = _key(prefix, loc)
    kind = err["type"]
    value = err.get("input")
    if kind == "extra_forbidden":
        name = str(loc[-1])
        known = _known_keys(loc)
        hint = suggestion(name, known) if known else ""
        listing = f"; known keys: {', '.join(known)}" if known and not hint else ""
        return ConfigError(f"unknown key {name!r}{hint}{listing}", key=key, file=label)
    if kind == "missing":
        return ConfigError("missing required key", key=key, file=label)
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
