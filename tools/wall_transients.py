"""Braking transients where a wall engages: the configured walls against the paper's (no lookahead).

For every variant of the given configs (default: configs/humanoids/*.yaml and configs/paper/*.yaml)
it plans twice, with the config's walls and with ``fields.com.lookahead=0 fields.rom.lookahead=0``
(the paper's walls, on the present state), and prints one markdown row per plan (the uniform and
the adapted one when the config adapts): the peak joint acceleration [rad/s^2], the peak hand
acceleration [m/s^2], Q_peak [N m], the smallest vertical ground reaction against the weight and the
largest |F_t| / F_n of the total ground reaction (Newton: ``M (a_com - g)``, world axes), the final
error [mm] and the CoM margin [mm]. It writes nothing (see docs/method.md, "Walls that look ahead")::

    python tools/wall_transients.py [CONFIG ...]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pmp_pin.config import load_config  # noqa: E402
from pmp_pin.runner import Plan, RunResult, run  # noqa: E402

PAPER_WALLS = ["fields.com.lookahead=0", "fields.rom.lookahead=0"]


def measure(result: RunResult, plan: Plan) -> dict:
    """The transient's figures of one plan."""
    robot = result.scenario.robot
    model, traj = robot.model, plan.trajectory
    data = model.createData()
    frame = result.scenario.focal.frame_id
    gravity = np.asarray(model.gravity.linear)
    mass = pin.computeTotalMass(model)
    hand, force = [], []
    for q, v, a in zip(traj.q, traj.v, traj.a, strict=True):
        pin.forwardKinematics(model, data, q, v, a)
        pin.updateFramePlacements(model, data)
        acc = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        hand.append(np.linalg.norm(acc.linear))
        pin.centerOfMass(model, data, q, v, a)
        force.append(mass * (data.acom[0] - gravity))  # the ground's push on the whole body
    force = np.array(force)
    up = -gravity / np.linalg.norm(gravity)
    normal = force @ up
    tangential = np.linalg.norm(force - np.outer(normal, up), axis=1)
    m = plan.metrics
    return {
        "acc": float(np.abs(traj.a[:, robot.actuated_v_idx]).max()),
        "hand": float(max(hand)),
        "q_peak": plan.torques.q_peak,
        "fz": float(normal.min() / (mass * np.linalg.norm(gravity))),
        "ratio": float((tangential / normal).max()),
        "error": 1000 * m["final_error_m"],
        "margin": None if m["com_min_margin_m"] is None else 1000 * m["com_min_margin_m"],
    }


def plans(path: Path, overrides: list[str]) -> dict[str, dict]:
    """Measured plans of a config, keyed ``config/variant (uniform|adapted)``."""
    result = run(load_config(path, overrides), progress=False)
    out = {}
    for name, r in (result.variants or {result.name: result}).items():
        key = f"{result.name}/{name}"
        if r.initial is not None:
            out[f"{key} (uniform)"] = measure(r, r.initial)
            out[f"{key} (adapted)"] = measure(r, r.plan)
        else:
            out[key] = measure(r, r.plan)
    return out


def main(argv: list[str]) -> int:
    paths = [Path(p) for p in argv] or sorted((ROOT / "configs").glob("*/*.yaml"))
    print(
        "| plan | peak q_ddot [rad/s^2] | hand [m/s^2] | Q_peak [N m] | min F_z / M g "
        "| max F_t / F_n | final error [mm] | CoM margin [mm] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for path in paths:
        paper, configured = plans(path, PAPER_WALLS), plans(path, [])
        for key, new in configured.items():
            old = paper[key]

            def pair(name: str, fmt: str, old=old, new=new) -> str:
                if new[name] is None:
                    return "-"
                return f"{old[name]:{fmt}} -> {new[name]:{fmt}}"

            cells = [
                pair("acc", ".2f"),
                pair("hand", ".2f"),
                pair("q_peak", ".1f"),
                pair("fz", ".3f"),
                pair("ratio", ".2f"),
                pair("error", ".3f"),
                pair("margin", ".1f"),
            ]
            print(f"| {key} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
