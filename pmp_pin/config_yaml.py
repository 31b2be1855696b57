"""Reading a config's YAML: the safe loader, duplicate keys refused, and bounds on what it builds.

A config is parsed twice: first as parser events (:func:`_walk_events`), which locates a syntax
error inside the key path it interrupts, finds duplicate keys, and refuses nesting, alias bombs and
huge integers before anything is built; then loaded by PyYAML's safe loader (libyaml's when
installed). Part of :mod:`pmp_pin.config`.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import yaml

from .config_messages import _key
from .errors import ConfigError, LimitError
from .schema_types import show as _show

TOP = "<top>"
"""Key path of the whole document in messages (an empty file, a list instead of a mapping...)."""


MAX_CONFIG_BYTES = 256 * 1024
"""[bytes] largest config file read (the repository's largest is under 3 kB)."""
MAX_YAML_DEPTH = 100
"""Deepest nesting of mappings and lists, aliases expanded (a config needs 4)."""
MAX_YAML_NODES = 20_000
"""Most values (scalars, mappings, lists) a config may hold once its aliases are expanded."""
MAX_INT_CHARS = 400
"""Longest integer literal read; an integer must also lie within the float range (~1.8e308)."""


def read_yaml(text: str, label: str) -> Any:
    """Parse YAML safely, refusing duplicate keys and bombs, with errors naming the key path.

    ``yaml.safe_load`` keeps the last of two equal keys without a word; a config with ``task:``
    twice would silently lose the first. The text is first walked as parser events, which locates
    a syntax error inside the key path it interrupts, finds duplicate keys, and bounds what loading
    would build: nesting deeper than :data:`MAX_YAML_DEPTH`, more than :data:`MAX_YAML_NODES`
    values once aliases are expanded (an alias bomb), a recursive alias, and integer literals
    longer than :data:`MAX_INT_CHARS` are refused before anything is built. Then it is loaded.

    Raises:
        ConfigError: for a syntax error, a duplicate key or a limit, naming the key path and line.
    """
    fast = _FastLoader is not None
    if fast:
        try:
            places = _walk_events(text, label, yaml.CSafeLoader)
        except _SyntaxError:  # the pure-Python parser words syntax errors (and the tests pin them)
            fast = False
    if not fast:
        places = _walk_events(text, label, yaml.SafeLoader)
    try:
        return yaml.load(text, Loader=_FastLoader if fast else _Loader)  # safe loaders
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        key = places.get((mark.line, mark.column), TOP) if mark is not None else TOP
        raise ConfigError(f"YAML error: {_yaml_problem(exc)}", key=key, file=label) from exc


class _SyntaxError(Exception):
    """libyaml refused the text: the pure-Python parser walks it again for the message."""


class _ValueErrors:
    """A safe loader whose value errors (``2001-13-45`` as a date) are YAML errors."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, OverflowError) as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {_show(node.value)}: {exc}", node.start_mark
            ) from exc


class _Loader(_ValueErrors, yaml.SafeLoader):
    """``yaml.SafeLoader`` (pure Python)."""


_FastLoader: type | None = None
"""``yaml.CSafeLoader`` (libyaml: the same events and values, ~20 times faster), when installed."""
if getattr(yaml, "CSafeLoader", None) is not None:

    class _FastLoader(_ValueErrors, yaml.CSafeLoader):  # type: ignore[no-redef]
        """``yaml.CSafeLoader``."""


_RESOLVER = yaml.resolver.Resolver()
_INT_TAG = "tag:yaml.org,2002:int"


class _Node:
    """A mapping or sequence being parsed: its current key or index and the keys seen."""

    def __init__(self, kind: str, anchor: str | None = None, start: int = 0):
        self.kind = kind
        self.key: Any = None
        self.index = -1
        self.expect_key = True
        self.seen: dict[str, int] = {}
        self.anchor = anchor
        self.start = start
        """Values counted before this one (its size is the count at its end minus this)."""
        self.height = 1
        """Levels of nesting inside it, itself included (aliases expanded)."""


def _path_of(stack: list[_Node], inner: bool = False) -> str:
    """The key path of the parser's position; ``inner`` keeps the innermost key/index."""
    loc: list = []
    for i, node in enumerate(stack):
        keep = inner or i < len(stack) - 1  # the innermost key only while its value is parsed
        if node.kind == "map" and node.key is not None and (keep or not node.expect_key):
            loc.append(str(node.key))
        elif node.kind == "seq" and node.index >= 0 and keep:
            loc.append(node.index)
    return _key("", tuple(loc[:_PATH_PARTS])) if loc else TOP


_PATH_PARTS = 6
"""A key path in a message names at most this many levels (a 100-deep list is not spelled out)."""


def _walk_events(text: str, label: str, parser: type) -> dict[tuple[int, int], str]:
    """Check the parser events of ``text`` (see :func:`read_yaml`), parsed by ``parser``.

    Returns:
        The key path of each scalar, by its (line, column): where a value that fails to load is.

    Raises:
        ConfigError: for a syntax error (``parser`` is ``yaml.SafeLoader``), a duplicate key or
            a limit.
        _SyntaxError: for a syntax error found by another parser (libyaml).
    """
    stack: list[_Node] = []
    places: dict[tuple[int, int], str] = {}
    expanded: dict[str, tuple[int, int]] = {}  # anchor -> (values, height) once complete
    count = 0  # values so far, aliases expanded
    node_events = (
        yaml.ScalarEvent,
        yaml.AliasEvent,
        yaml.MappingStartEvent,
        yaml.SequenceStartEvent,
    )

    def refuse(message: str, event, kind: type[ConfigError] = LimitError) -> ConfigError:
        mark = event.start_mark
        return kind(
            f"{message} (line {mark.line + 1}, column {mark.column + 1})",
            key=_path_of(stack, inner=True),
            file=label,
        )

    try:
        for event in yaml.parse(text, Loader=parser):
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
                        count += 1
                        continue
                else:
                    top.expect_key = True
            if isinstance(event, node_events):
                size, height = 1, 0
                if isinstance(event, yaml.AliasEvent):
                    if event.anchor in (n.anchor for n in stack):
                        raise refuse(
                            f"alias *{event.anchor} refers to a value that contains it "
                            "(a recursive structure)",
                            event,
                            ConfigError,
                        )
                    size, height = expanded.get(event.anchor, (1, 0))
                    if len(stack) + height > MAX_YAML_DEPTH:
                        raise refuse(
                            f"alias *{event.anchor} nests values more than {MAX_YAML_DEPTH} "
                            "levels deep",
                            event,
                        )
                count += size
                if count > MAX_YAML_NODES:
                    raise refuse(
                        f"the document holds more than {MAX_YAML_NODES} values"
                        + (" once its aliases are expanded" if expanded else ""),
                        event,
                    )
                if stack and height:
                    stack[-1].height = max(stack[-1].height, height + 1)
            if isinstance(event, yaml.ScalarEvent):
                places[(event.start_mark.line, event.start_mark.column)] = _path_of(
                    stack, inner=True
                )
                if event.anchor is not None:
                    expanded[event.anchor] = (1, 0)
                if len(event.value) > MAX_INT_CHARS and _is_int(event):
                    raise refuse(
                        f"an integer of {len(event.value)} characters: numbers must lie "
                        f"within the float range (about {sys.float_info.max:.1e})",
                        event,
                    )
            elif isinstance(event, yaml.MappingStartEvent | yaml.SequenceStartEvent):
                if len(stack) >= MAX_YAML_DEPTH:
                    raise refuse(
                        f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep", event
                    )
                kind = "map" if isinstance(event, yaml.MappingStartEvent) else "seq"
                stack.append(_Node(kind, event.anchor, count - 1))
            elif isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                node = stack.pop()
                if node.anchor is not None:
                    expanded[node.anchor] = (count - node.start, node.height)
                if stack:
                    stack[-1].height = max(stack[-1].height, node.height + 1)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if parser is not yaml.SafeLoader and "maximum nesting depth" in str(exc) and mark:
            raise LimitError(  # libyaml's own limit (1000 levels) is far beyond ours
                f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep "
                f"(line {mark.line + 1}, column {mark.column + 1})",
                key=_path_of(stack, inner=True),
                file=label,
            ) from exc
        if parser is not yaml.SafeLoader:
            raise _SyntaxError from exc
        raise ConfigError(
            f"YAML syntax error: {_yaml_problem(exc)}", key=_path_of(stack), file=label
        ) from exc
    return places


def _is_int(event: yaml.ScalarEvent) -> bool:
    """Whether a scalar event would load as an integer (plain and resolved, or tagged ``!!int``)."""
    if event.tag not in (None, "!"):
        return event.tag == _INT_TAG
    return bool(event.implicit[0]) and (
        _RESOLVER.resolve(yaml.ScalarNode, event.value, (True, False)) == _INT_TAG
    )


def _yaml_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return problem


def _check_numbers(node: Any, label: str, prefix: str, path: tuple = ()) -> None:
    """Refuse NaN, infinities (YAML's ``.nan``/``.inf``) and integers beyond the float range.

    The walk uses its own stack (no recursion), so any nesting :func:`read_yaml` admits is fine.
    """
    todo: list[tuple[Any, tuple]] = [(node, path)]
    seen: set[int] = set()  # containers checked (aliases share them; data built in code may loop)
    while todo:
        value, loc = todo.pop()
        if isinstance(value, dict | list | tuple):
            if id(value) in seen:
                continue
            seen.add(id(value))
            if len(loc) - len(path) >= MAX_YAML_DEPTH:
                raise LimitError(
                    f"mappings and lists nest more than {MAX_YAML_DEPTH} levels deep",
                    key=_key(prefix, loc[: len(path) + _PATH_PARTS]),
                    file=label,
                )
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(
                f"must be a finite number, got {value}", key=_key(prefix, loc), file=label
            )
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _FLOAT_MAX:
            raise LimitError(
                f"the integer {_show(value)} ({len(str(abs(value)))} digits) lies beyond the "
                f"float range (about {_FLOAT_MAX:.1e})",
                key=_key(prefix, loc),
                file=label,
            )
        if isinstance(value, dict):
            todo.extend((v, (*loc, k)) for k, v in reversed(value.items()))
        elif isinstance(value, list | tuple):
            todo.extend((v, (*loc, i)) for i, v in reversed(list(enumerate(value))))


_FLOAT_MAX = sys.float_info.max
