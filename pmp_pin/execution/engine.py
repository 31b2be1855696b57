"""The physics engine import: MuJoCo comes from the optional ``sim`` extra.

Every module of :mod:`pmp_pin.execution` imports MuJoCo through :func:`import_mujoco`, so a missing
install is one :class:`~pmp_pin.errors.ExecutionError` with the command that fixes it (the CLI
prints it as one line and exits 2), never an ``ImportError`` traceback.
"""

from __future__ import annotations

from types import ModuleType

from ..errors import ExecutionError

ENGINES = ("mujoco",)
"""Physics engines ``execution.engine`` may name."""

INSTALL_HINT = 'pip install "pmp-pin[sim]"'
"""The command that installs the engine."""


def import_mujoco() -> ModuleType:
    """Import MuJoCo.

    Raises:
        ExecutionError: when the ``mujoco`` package is not installed.
    """
    try:
        import mujoco
    except ImportError as exc:
        raise ExecutionError(
            f"executing a plan needs MuJoCo, which is not installed ({exc}): {INSTALL_HINT}",
            key="execution.engine",
        ) from exc
    return mujoco


def check_engine(engine: str) -> None:
    """Check that ``engine`` can run here (before any planning is spent on a run).

    Raises:
        ExecutionError: for an unknown engine or a missing install.
    """
    if engine not in ENGINES:
        raise ExecutionError(
            f"unknown engine {engine!r}; use one of {', '.join(ENGINES)}", key="execution.engine"
        )
    import_mujoco()
