"""The compliance matrix ``C`` (eq. 6): how much each degree of freedom yields to the torque.

``C`` is diagonal. Its actuated part is the paper's ``Cvec`` (one value per actuated dof, all ones by
default); a floating base has its own rows (``base``: translation [m/(N s)] and rotation
[rad/(N m s)]), set explicitly so they are never compliant by accident.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .checks import number
from .errors import ModelError, suggestion
from .robot import Robot


def compliance_vector(
    robot: Robot,
    cvec: Sequence[float] | Mapping[str, float] | np.ndarray | None = None,
    *,
    base: float | Sequence[float] = 1.0,
    default: float = 1.0,
) -> np.ndarray:
    """Build the diagonal of ``C`` over the velocity space, shape (nv,).

    Args:
        robot: The robot.
        cvec: Actuated compliances: a sequence of ``robot.n_actuated`` values in model order, a
            mapping from joint name to value (others get ``default``), or None (all ``default``).
        base: Compliance of the floating base rows: one value or six (ignored for a fixed base).
        default: Value of the actuated joints not named in a mapping.

    Returns:
        The compliance per velocity index.

    Raises:
        ModelError: for a wrong length, an unknown joint, or a negative or non-finite value.
    """
    c = np.zeros(robot.nv)
    act = robot.actuated_v_idx
    default = number("compliance default", default, minimum=0.0)
    if cvec is None:
        c[act] = default
    elif isinstance(cvec, Mapping):
        c[act] = default
        names = robot.actuated_joint_names
        for name, value in cvec.items():
            if name not in names:
                raise ModelError(
                    f"compliance: unknown actuated joint {name!r}{suggestion(str(name), names)}"
                )
            joint = robot.model.joints[robot.joint_id(name)]
            c[joint.idx_v : joint.idx_v + joint.nv] = number(f"compliance of {name!r}", value)
    else:
        if isinstance(cvec, str):
            raise ModelError(
                f"compliance must be numbers or a mapping joint -> number, got {cvec!r}"
            )
        try:
            values = np.array(cvec, dtype=float).ravel()
        except (TypeError, ValueError) as exc:
            raise ModelError(f"compliance must be numbers: {exc}") from None
        if values.shape != (len(act),):
            raise ModelError(
                f"compliance needs {len(act)} values (one per actuated dof: "
                f"{', '.join(robot.actuated_dof_names[:8])}{'...' if len(act) > 8 else ''}), "
                f"got {values.size}"
            )
        c[act] = values
    try:
        b = np.array(base, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise ModelError(f"base compliance must be numbers: {exc}") from None
    if b.shape not in ((1,), (6,)):
        raise ModelError(
            f"base compliance needs one value or 6 (translation x y z, rotation x y z), got {b.size}"
        )
    if robot.floating_base:
        c[robot.base_v_idx] = np.broadcast_to(b, (6,))
    if not np.all(np.isfinite(c)) or np.any(c < 0):
        raise ModelError(f"compliance values must be finite and >= 0, got {c[act]}")
    if not np.any(c[act] > 0):
        raise ModelError("at least one actuated joint needs a positive compliance")
    return c
