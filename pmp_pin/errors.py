"""Exception hierarchy of pmp_pin.

Every error a user can cause by their input derives from :class:`PmpError`. Each carries an optional
``file`` and ``key`` (a dotted path into the config) so that the CLI can print the single line
``pmp-pin: error: <file>: <key.path>: <message>``. Library code raises with the message only; the
config layer adds the file and key where it knows them (:meth:`PmpError.at`).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class PmpError(Exception):
    """Base class of every pmp_pin error caused by the input (config, model, task)."""

    def __init__(self, message: str, *, key: str | None = None, file: str | None = None):
        super().__init__(message)
        self.message = message
        self.key = key
        self.file = file

    def at(self, *, key: str | None = None, file: str | None = None) -> PmpError:
        """Attach a config key and file where they are not set yet, and return ``self``."""
        if self.key is None and key is not None:
            self.key = key
        if self.file is None and file is not None:
            self.file = file
        return self

    def under(self, prefix: str) -> PmpError:
        """Prefix the key with ``prefix`` (a variant's ``variants[i]``) and return ``self``.

        ``variants[1]`` + ``integrator.dt`` gives ``variants[1].integrator.dt``; a key that already
        starts with the prefix is kept.
        """
        if self.key is None:
            self.key = prefix
        elif not (self.key == prefix or self.key.startswith((f"{prefix}.", f"{prefix}["))):
            self.key = f"{prefix}.{self.key}"
        return self

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.key) if p]
        return ": ".join([*parts, self.message])


class ConfigError(PmpError):
    """A config file or value is malformed: syntax, unknown key, wrong type or value."""


class LimitError(ConfigError):
    """A well-formed input beyond a documented limit.

    A run too long (:mod:`pmp_pin.budget`), a YAML document too large, too deep or with too many
    values (:func:`pmp_pin.config.read_yaml`).
    """


class ModelError(PmpError):
    """A robot model cannot be loaded or used: missing file, bad URDF, unknown frame or joint."""


class MeshPathError(ModelError):
    """A URDF's mesh may not be read: outside the URDF's package tree, missing, or not a mesh."""


class TaskError(PmpError):
    """A task cannot start: start posture outside the support or beyond joint limits."""


class DivergenceError(PmpError):
    """The integration produced a non-finite or runaway state.

    Attributes:
        details: What the message says, as data (time, method, ``dt``, step, field...; see
            :func:`pmp_pin.integrator.check_step`), or empty.
    """

    def __init__(self, message: str, *, key: str | None = None, file: str | None = None):
        super().__init__(message, key=key, file=file)
        self.details: dict = {}

    def with_details(self, details: dict) -> DivergenceError:
        """Keep ``details`` and return ``self``."""
        self.details = dict(details)
        return self

    def located(self, **where) -> DivergenceError:
        """Add where it happened (``step=(n, steps)``, ``phase="relaxation"``) where not known yet.

        The message is rebuilt from the details; an error without details is returned as it is.
        """
        if not self.details:
            return self
        from .integrator import divergence_message

        for name, value in where.items():
            if self.details.get(name) is None:
                self.details[name] = value
        self.message = divergence_message(self.details)
        self.args = (self.message,)
        return self


class ExecutionError(PmpError):
    """A plan cannot be executed in the physics engine: engine missing, model not convertible."""


class OutputError(PmpError):
    """An output path cannot be used: not a run folder, protected, or not writable (``--out``)."""


def close_matches(name: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """Return up to ``n`` names of ``candidates`` close to ``name`` (case-insensitive)."""
    candidates = list(candidates)
    lower = {c.lower(): c for c in candidates}
    hits = difflib.get_close_matches(name.lower(), list(lower), n=n, cutoff=0.5)
    contains = [c for c in candidates if name.lower() in c.lower() and c not in hits]
    found = [lower[h] for h in hits] + contains
    return found[:n]


def suggestion(name: str, candidates: Iterable[str]) -> str:
    """Return ``" (did you mean 'a', 'b'?)"`` for close matches, or an empty string."""
    found = close_matches(name, candidates)
    if not found:
        return ""
    return " (did you mean " + ", ".join(repr(f) for f in found) + "?)"


def first_line(exc: BaseException) -> str:
    """The first line of an exception's text (its type's name when it has none)."""
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
