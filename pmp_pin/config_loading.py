"""Loading a config: the file read, ``--set`` overrides merged, the data validated into a Config.

Part of :mod:`pmp_pin.config` (which re-exports every public name here).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from .budget import MAX_STEPS, check_max_steps
from .config import RunSpec, TaskSpec, _move_duration
from .config_messages import _key, _kind, _translate
from .config_yaml import MAX_CONFIG_BYTES, TOP, _check_numbers, read_yaml
from .errors import ConfigError, LimitError, suggestion
from .schema_types import show as _show


@dataclass
class Config:
    """A validated config.

    Attributes:
        spec: The validated content.
        raw: The content as plain data (overrides applied), as written to ``config.yaml``.
        path: The file it came from (None for a config built in code).
        base_dir: Directory that relative paths are resolved against.
        max_steps: Integration steps the run may take in all (:data:`pmp_pin.budget.MAX_STEPS`;
            ``--max-steps`` raises it); not part of the file.
    """

    spec: RunSpec
    raw: dict
    path: Path | None = None
    base_dir: Path = field(default_factory=Path.cwd)
    max_steps: int = MAX_STEPS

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
                f"no variant {name!r}{suggestion(str(name), names)}",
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
            merged,
            path=self.path,
            base_dir=self.base_dir,
            prefix=f"variants[{index}]",
            max_steps=self.max_steps,
        )

    def resolved(self) -> dict:
        """The config's data with every default filled in and file paths made absolute.

        This is what a run folder's ``config.yaml`` holds: loading it from anywhere reproduces the
        run (``robot.urdf``, ``robot.srdf``, ``robot.package_dirs`` and ``robot.allow_mesh_paths``
        no longer depend on the original file's folder).
        """
        data = self.spec.model_dump(mode="json", exclude_none=False)
        robot = data["robot"]
        for key in ("urdf", "srdf"):
            if robot.get(key):
                robot[key] = str(self.resolve(robot[key]))
        for key in ("package_dirs", "allow_mesh_paths"):
            robot[key] = [str(self.resolve(d)) for d in robot.get(key, [])]
        for obstacle in data.get("obstacles") or []:
            if obstacle.get("mesh"):  # absolute, and readable from the run folder's copy too
                obstacle["mesh"] = str(self.resolve(obstacle["mesh"]))
                if obstacle["mesh"] not in robot["allow_mesh_paths"]:
                    robot["allow_mesh_paths"].append(obstacle["mesh"])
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
    if len(value) > MAX_CONFIG_BYTES:
        raise LimitError(
            f"the value is longer than {MAX_CONFIG_BYTES // 1024} KiB", key=key.strip()
        )
    try:
        parsed = read_yaml(value, "--set") if value.strip() else None
    except ConfigError as exc:
        where = "" if exc.key == TOP else f" at {exc.key}"
        problem = exc.message
        for prefix in ("YAML syntax error: ", "YAML error: "):
            if problem.startswith(prefix):
                problem = f"is not valid YAML ({problem[len(prefix) :]}{where})"
                break
        else:
            problem = f"is refused{where}: {problem}"
        raise type(exc)(f"value {_show(value)} {problem}", key=key.strip()) from None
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


def load_config(
    path: str | Path,
    overrides: list[str] | tuple[str, ...] = (),
    *,
    max_steps: int = MAX_STEPS,
) -> Config:
    """Read and validate a config file.

    Args:
        path: The YAML file.
        overrides: ``key.path=value`` strings applied before validation.
        max_steps: Integration steps a run may take in all (``pmp-pin --max-steps``); a config
            estimated above it is refused (see :mod:`pmp_pin.budget`).

    Returns:
        The validated config (each variant is validated too).

    Raises:
        ConfigError: naming the file and key for any problem (:class:`LimitError` for a file or
            a run beyond a limit).
    """
    max_steps = check_max_steps(max_steps)
    if isinstance(overrides, str):  # one override given as a string, not a list of them
        overrides = [overrides]
    if not isinstance(overrides, list | tuple) or not all(isinstance(o, str) for o in overrides):
        raise ConfigError(
            f"overrides must be a list of 'key.path=value' strings, got {overrides!r}"
        )
    if not isinstance(path, str | PathLike):
        raise ConfigError(f"the config path must be a file path, got {path!r}")
    path = Path(path)
    label = str(path)
    if not path.is_file():
        raise ConfigError(
            "config file not found" if not path.exists() else "not a file", file=label
        )
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise LimitError(
                f"the file is larger than {MAX_CONFIG_BYTES // 1024} KiB: not a task config",
                key=TOP,
                file=label,
            )
        text = data.decode("utf-8")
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
    config = from_dict(raw, path=path, base_dir=path.resolve().parent, max_steps=max_steps)
    for name in config.variant_names:
        config.variant(name)  # validate every variant up front
    return config


def from_dict(
    raw: dict,
    *,
    path: Path | None = None,
    base_dir: Path | None = None,
    prefix: str = "",
    max_steps: int = MAX_STEPS,
) -> Config:
    """Validate config data given as a mapping.

    Args:
        raw: The data.
        path: The file it came from (for messages).
        base_dir: Directory for relative paths (default: the file's folder or the cwd).
        prefix: Key path prefix for messages (a variant's ``variants[i]``).
        max_steps: Integration steps a run may take in all (see :func:`load_config`).

    Raises:
        ConfigError: naming the key for any problem.
    """
    max_steps = check_max_steps(max_steps)
    label = str(path) if path is not None else "<config>"
    if not isinstance(raw, dict):
        raise ConfigError(
            f"the config must be a mapping of keys (robot:, task:, ...), got {_kind(raw)}",
            key=_key(prefix, ()),
            file=label,
        )
    _check_numbers(raw, label, prefix)
    try:
        spec = RunSpec.model_validate(raw)
    except ValidationError as exc:
        raise _translate(exc, raw, label, prefix) from None
    if not spec.variants:  # a suite's base is only the template of its variants
        try:
            check_length(spec, max_steps)
        except ConfigError as exc:
            if prefix and exc.key:
                exc.key = f"{prefix}.{exc.key}"
            raise exc.at(file=label) from None
    base = base_dir or (path.resolve().parent if path is not None else Path.cwd())
    return Config(spec=spec, raw=copy.deepcopy(raw), path=path, base_dir=base, max_steps=max_steps)


def check_length(spec: RunSpec, max_steps: int = MAX_STEPS) -> int:
    """Refuse a config whose plan takes too many steps or samples (see :mod:`pmp_pin.budget`).

    Returns:
        The estimated integration steps of one plan.

    Raises:
        LimitError: naming ``task.duration``, ``task.settle``, ``integrator.dt`` or
            ``integrator.record_dt``.
    """
    from .budget import PLAN_KEYS, check_plan
    from .grid import DEFAULT_DT, DEFAULT_RECORD_DT

    task, integ = spec.task, spec.integrator
    dt = integ.dt or DEFAULT_DT[integ.method]
    return check_plan(
        task.motion_duration(),
        task.settle,
        dt,
        integ.record_dt or max(dt, DEFAULT_RECORD_DT),
        default_dt=DEFAULT_DT[integ.method],
        default_record_dt=DEFAULT_RECORD_DT,
        max_steps=max_steps,
        keys={**PLAN_KEYS, "duration": _duration_key(task)},
    )


def _duration_key(task: TaskSpec) -> str:
    """The key that sets a task's length: ``task.duration``, or the sequence / effectors."""
    if task.effectors is not None:
        durations = [_move_duration(e, task.duration) for e in task.effectors]
        i = durations.index(max(durations))
        eff = task.effectors[i]
        if eff.sequence is not None:
            return f"task.effectors[{i}].sequence"
        return f"task.effectors[{i}].duration" if eff.duration is not None else "task.duration"
    return "task.sequence" if task.sequence is not None else "task.duration"
