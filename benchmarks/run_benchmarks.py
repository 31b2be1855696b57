"""pmp_pin benchmarks: every figure a ratio measured in this one run (machines are noisy).

Usage::

    python benchmarks/run_benchmarks.py            # all, writes docs/performance.md
    python benchmarks/run_benchmarks.py --quick    # fewer repeats
    python benchmarks/run_benchmarks.py --no-pink  # without the Pink side-by-side

Measured:

1. a 1 s planar reach (configs/paper/fig3.yaml without adaptation): the default linearly-implicit
   integrator against the reference (explicit Euler at 0.1 ms, the paper's method) and against the
   Pinocchio kernel floor (the same number of steps of the kinematics calls alone), with the
   accuracy against the reference (hand path, Q_peak, final error);
2. the full Fig. 3 adaptation (at most 15 steps: the descent may stop earlier), on all cores and
   on one;
3. a 1 s Talos reach (right hand +0.3 m forward, both soles held): implicit against the reference
   (explicit Euler needs soft foot anchors to be stable at 0.1 ms, so both are also run with the
   reference's 2e3 N/m anchors), and the default (stiff anchors) for the feet drift;
4. the cost of the dynamic feasibility on Talos plans (:mod:`pmp_pin.feasibility`): the contact
   split in the feet's wrench cones (the QP of :mod:`pmp_pin.contact`, for the plan's torques and
   their static part) and the feasibility metrics, each timed alone on the plan's own data,
   against the rest of the plan;
5. the same Talos reach with Pink (pin-pink + daqp, ``pip install -e ".[bench]"``): feet, CoM and
   posture tasks, configuration and velocity limits, at dt = 1 ms and at pmp_pin's 5 ms; Pink's
   loop timed alone (target update, ``solve_ik``, integration), its metrics computed afterwards
   from the recorded q's; hand error, tracking lag, feet drift, CoM margin and joint-limit margin
   for both;
6. the same Talos plan executed in MuJoCo (``pip install -e ".[sim]"``) at its 1 ms step: model
   build, settle, plan and hold, against the floor of bare ``mj_step`` calls for as many steps.
7. the cold start: ``pmp-pin run`` of the planar reach (no page, no figures) as a fresh process
   against ``benchmarks/plain_reach.py`` (the same reach as a plain numpy + Pinocchio script with
   explicit Euler at 0.1 ms), and ``pmp-pin --help``; interleaved, medians of wall and CPU time.
8. sweeps (``--only sweep`` runs this part alone and keeps the others from ``results.json``): the
   1000-target workspace map (configs/sweeps/workspace.yaml) through ``pmp-pin sweep`` on all
   cores, start-up and figures included; the same tasks on one and two workers (scaling) and in
   one process without the sweep (the per-task overhead); 200 adapted tasks
   (configs/sweeps/adapted.yaml) through ``pmp-pin sweep``; both sweeps through a Dask
   ``LocalCluster`` against the local pool.
9. Talos plans with the self-collision field against the same plans without it (the forward reach
   and the reach across the body of ``configs/humanoids/talos_self_collision.yaml``), and the
   table reach with its obstacle against the same reach without it: the ratio of their times and
   how many exact (coal) distances the broad phase leaves per step.
10. the offline page (``scene.html``) of the planar reach and of Talos' forward and low reaches:
   its size, gzip-compressed and not, and the time of one export (best of a few, in this process).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pmp_pin.config import load_config  # noqa: E402
from pmp_pin.fields.com import ComField  # noqa: E402
from pmp_pin.runner import plan, run  # noqa: E402
from pmp_pin.scenario import build_scenario  # noqa: E402
from pmp_pin.state import RobotState  # noqa: E402

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
TALOS = ROOT / "configs" / "humanoids" / "talos_reach.yaml"
SWEEP_MAP = ROOT / "configs" / "sweeps" / "workspace.yaml"
SWEEP_ADAPTED = ROOT / "configs" / "sweeps" / "adapted.yaml"
TALOS_SELF = ROOT / "configs" / "humanoids" / "talos_self_collision.yaml"
TALOS_TABLE = ROOT / "configs" / "humanoids" / "talos_table.yaml"
SOFT_FEET = ["fields.feet.stiffness=2000", "fields.feet.rotational_stiffness=200"]
REFERENCE = ["integrator.method=euler", "integrator.dt=1e-4"]


def best_time(fn, repeat: int) -> tuple[float, object]:
    """Smallest wall-clock time of ``repeat`` calls [s] and the last result.

    One untimed call first: what is paid once per process (loading the compiled kernels from
    numba's cache, first touches of the data) is not what a repeated plan costs.
    """
    best, out = np.inf, fn()
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def kernel_floor(scenario, steps: int, samples: int, repeat: int) -> float:
    """Time of the Pinocchio calls one plan makes, alone [s].

    Per step: ``computeJointJacobians``, ``updateFramePlacements``, ``jacobianCenterOfMass``, one
    ``getFrameJacobian`` per frame the fields read, ``integrate``; per sample: ``rnea`` and
    ``computeGeneralizedGravity`` (and the feet Jacobians of the contact split).
    """
    robot = scenario.robot
    model, data = robot.model, robot.model.createData()
    frames = {robot.ee_frame_id}
    for f in scenario.composer.fields:
        for attr in ("frame_id",):
            if getattr(f, attr, None) is not None:
                frames.add(getattr(f, attr))
        frames.update(getattr(f, "frame_ids", []))
    frames = sorted(frames)
    feet = [robot.frame_id(f) for f in scenario.feet] if robot.floating_base else []
    q, dq, zero = robot.q0.copy(), np.zeros(model.nv), np.zeros(model.nv)
    world = pin.LOCAL_WORLD_ALIGNED

    def loop():
        for _ in range(steps):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.jacobianCenterOfMass(model, data, False)
            for fid in frames:
                pin.getFrameJacobian(model, data, fid, world)
            pin.integrate(model, q, dq)
        for _ in range(samples):
            pin.rnea(model, data, q, zero, zero)
            pin.computeGeneralizedGravity(model, data, q)
            if feet:
                pin.computeJointJacobians(model, data, q)
                for fid in feet:
                    pin.getFrameJacobian(model, data, fid, world)

    return best_time(loop, repeat)[0]


def path_difference(traj, ref) -> float:
    """Largest distance between a hand path and the reference's at the same times [m]."""
    interp = np.column_stack(
        [np.interp(traj.t, ref.t, ref.p_ee[:, k]) for k in range(ref.p_ee.shape[1])]
    )
    return float(np.linalg.norm(traj.p_ee - interp, axis=1).max())


def plan_case(config_path, overrides, repeat):
    scenario = build_scenario(load_config(config_path, overrides))
    seconds, p = best_time(lambda: plan(scenario), repeat)
    steps = p.trajectory.steps + p.trajectory.relaxation.steps
    floor = kernel_floor(scenario, steps, len(p.trajectory.t), repeat)
    return {"seconds": seconds, "plan": p, "steps": steps, "floor_s": floor, "scenario": scenario}


def accuracy(fast, ref) -> dict:
    pf, pr = fast["plan"], ref["plan"]
    return {
        "hand_path_vs_reference_mm": 1000 * path_difference(pf.trajectory, pr.trajectory),
        "q_peak_nm": pf.torques.q_peak,
        "q_peak_reference_nm": pr.torques.q_peak,
        "q_peak_vs_reference_pct": 100 * (pf.torques.q_peak / pr.torques.q_peak - 1),
        "final_error_mm": 1000 * pf.metrics["final_error_m"],
        "final_error_reference_mm": 1000 * pr.metrics["final_error_m"],
    }


def summary(case) -> dict:
    m = case["plan"].metrics
    return {
        "seconds": case["seconds"],
        "steps": case["steps"],
        "kernel_floor_s": case["floor_s"],
        "ratio_to_floor": case["seconds"] / case["floor_s"],
        "final_error_mm": 1000 * m["final_error_m"],
        "feet_drift_mm": None if m["foot_max_drift_m"] is None else 1000 * m["foot_max_drift_m"],
    }


def bench_planar(repeat: int) -> dict:
    ref = plan_case(FIG3, ["adaptation=null", *REFERENCE], max(1, repeat // 3))
    fast = plan_case(FIG3, ["adaptation=null"], repeat)
    return {
        "_fast_case": fast,
        "reference": summary(ref),
        "fast": summary(fast),
        "speedup_vs_reference": ref["seconds"] / fast["seconds"],
        **accuracy(fast, ref),
    }


def adaptation_floor(planar_fast: dict, evaluations: int, repeat: int) -> float:
    """Kernel floor of the Fig. 3 adaptation [s]: its inner plans (2 x dt, relaxation reused) and
    the two full plans (the first and the adapted one)."""
    from dataclasses import replace

    from pmp_pin.integrator import Integrator
    from pmp_pin.runner import ADAPTATION_DT_FACTOR

    scenario = planar_fast["scenario"]
    inner = replace(
        scenario, integrator=Integrator("implicit", ADAPTATION_DT_FACTOR * scenario.integrator.dt)
    )
    p = plan(inner, relaxed=planar_fast["plan"].trajectory.relaxation)
    floor_inner = kernel_floor(inner, p.trajectory.steps + 1, len(p.trajectory.t), repeat)
    return evaluations * floor_inner + 2 * planar_fast["floor_s"]


def bench_adaptation(repeat: int, planar_fast: dict) -> dict:
    out = {}
    for label, workers in (("all_cores", None), ("one_core", 1)):
        sets = [] if workers is None else [f"adaptation.workers={workers}"]
        config = load_config(FIG3, sets)
        seconds, result = best_time(lambda c=config: run(c, progress=False), repeat)
        m = result.metrics
        out[label] = {
            "seconds": seconds,
            "evaluations": m["adaptation_evaluations"],
            "steps": m["adaptation_steps"],
            "ms_per_plan": 1000 * seconds / m["adaptation_evaluations"],
            "q_peak_initial_nm": m["q_peak_initial_nm"],
            "q_peak_adapted_nm": m["q_peak_adapted_nm"],
        }
    from pmp_pin.adaptation import default_workers

    out["workers"] = default_workers()
    floor = adaptation_floor(planar_fast, out["one_core"]["evaluations"], repeat=3)
    out["kernel_floor_s"] = floor
    out["one_core"]["ratio_to_floor"] = out["one_core"]["seconds"] / floor
    out["all_cores"]["ratio_to_floor"] = out["all_cores"]["seconds"] / floor
    out["parallel_speedup"] = out["one_core"]["seconds"] / out["all_cores"]["seconds"]
    return out


def bench_talos(repeat: int) -> dict:
    base = ["variants=null"]
    ref = plan_case(TALOS, [*base, *REFERENCE, *SOFT_FEET], 1)
    fast_soft = plan_case(TALOS, [*base, *SOFT_FEET], repeat)
    fast = plan_case(TALOS, base, repeat)
    return {
        "reference_soft_feet": summary(ref),
        "fast_soft_feet": summary(fast_soft),
        "fast": summary(fast),
        "speedup_vs_reference": ref["seconds"] / fast["seconds"],
        **accuracy(fast_soft, ref),
        "_fast_case": fast,
    }


def bench_execution(repeat: int) -> dict:
    """Execute the 1 s Talos plan in MuJoCo: the whole of ``execute_plan`` and its parts."""
    import mujoco

    from pmp_pin.execution.run import execute_plan, mujoco_model

    scenario = build_scenario(load_config(TALOS, ["variants=null", "execution.engine=mujoco"]))
    p = plan(scenario)
    seconds, (ex, metrics) = best_time(lambda: execute_plan(scenario, p), repeat)
    build, (mj, tracking) = best_time(lambda: mujoco_model(scenario, p.trajectory.q[0]), repeat)
    steps = len(ex.t) + round(tracking.settle / ex.dt)

    def bare():
        data = mujoco.MjData(mj.model)
        data.qpos[:] = mj.qpos(p.trajectory.q[0])
        data.ctrl[:] = mj.joint_positions(p.trajectory.q[0])
        for _ in range(steps):
            mujoco.mj_step(mj.model, data)

    floor, _ = best_time(bare, repeat)
    return {
        "seconds": seconds,
        "build_seconds": build,
        "loop_seconds": ex.wall_time,
        "mj_step_floor_s": floor,
        "ratio_to_floor": seconds / floor,
        "steps": steps,
        "plan_s": float(ex.plan_end),
        "simulated_s": float(ex.t[-1]) + tracking.settle,
        "contacts": int(sum(len(f.geoms) for f in mj.feet)),
        "fell": metrics["fell"],
        "hand_final_error_mm": 1000 * metrics["hand_final_error_m"],
    }


def bench_feasibility(repeat: int) -> dict:
    """The contact split and the feasibility metrics against the rest of a Talos plan.

    ``plan`` does both; here each is also timed alone on the plan's data (the feet's placements
    and the ground wrenches of the motion and of its static part), and the ratio is their time
    over the plan's time without them.
    """
    from pmp_pin.contact import WrenchDistributor
    from pmp_pin.dynamics import GroundWrench
    from pmp_pin.feasibility import dynamics_profile

    out = {}
    config = load_config(TALOS)
    for name in ("forward", "low"):
        scenario = build_scenario(config.variant(name))
        seconds, p = best_time(lambda s=scenario: plan(s), repeat)
        robot, torques = scenario.robot, p.torques
        model, data = robot.model, robot.model.createData()
        ids = [s.frame_id for s in scenario.surfaces]
        n = len(p.trajectory.t)
        rot, pos = np.zeros((n, len(ids), 3, 3)), np.zeros((n, len(ids), 3))
        static = np.zeros((n, 6))
        ground = GroundWrench(model)
        for k, q in enumerate(p.trajectory.q):
            pin.framesForwardKinematics(model, data, q)
            for i, fid in enumerate(ids):
                rot[k, i], pos[k, i] = data.oMf[fid].rotation, data.oMf[fid].translation
            pin.computeGeneralizedGravity(model, data, q)
            static[k] = ground(data)

        def split(rot=rot, pos=pos, static=static, torques=torques, scenario=scenario):
            distributor = WrenchDistributor(scenario.surfaces)
            geometry = distributor.geometry(rot, pos)
            distributor.distribute(torques.ground_wrench, geometry)
            distributor.distribute(static, geometry)
            return distributor.counts

        split_s, counts = best_time(split, repeat)
        metrics_s, _ = best_time(
            lambda s=scenario, t=torques: dynamics_profile(s, t).metrics(), repeat
        )
        added = split_s + metrics_s
        m = p.metrics
        out[name] = {
            "plan_s": seconds,
            "split_s": split_s,
            "metrics_s": metrics_s,
            "added_ratio": added / (seconds - added),
            "samples": n,
            "split_counts": counts,
            "contact_infeasible_samples": m["contact_infeasible_samples"],
            "dynamically_feasible": m["dynamically_feasible"],
        }
    return out


def bench_collision(repeat: int) -> dict:
    """Plans with a distance field against the same plans without it (one process, one run)."""
    cases = (  # (what, config, overrides with the field, overrides without it)
        (
            "forward reach, self-collision",
            TALOS,
            ["variants=null", "fields.self_collision={}"],
            ["variants=null"],
        ),
        (
            "reach across the body, self-collision",
            TALOS_SELF,
            ["variants=null"],
            ["variants=null", "fields.self_collision=null"],
        ),
        ("table reach, obstacle", TALOS_TABLE, [], ["obstacles=null"]),
    )
    out = []
    for label, path, with_field, without in cases:
        plain = build_scenario(load_config(path, without))
        field_on = build_scenario(load_config(path, with_field))
        field = next(f for f in field_on.composer.fields if hasattr(f, "distances"))
        t_plain, _ = best_time(lambda sc=plain: plan(sc), repeat)
        before = field.distances.evaluations
        t_on, p = best_time(lambda sc=field_on: plan(sc), repeat)
        plans = repeat + 1
        steps = p.trajectory.steps + p.trajectory.relaxation.steps
        out.append(
            {
                "case": label,
                "config": str(path.relative_to(ROOT)),
                "pairs": field.distances.n_pairs,
                "seconds_without": t_plain,
                "seconds_with": t_on,
                "ratio": t_on / t_plain,
                "coal_per_step": (field.distances.evaluations - before) / plans / steps,
                "min_distance_mm": 1000 * p.metrics[field.metric],
            }
        )
    return {"cases": out}


PINK_STEPS_S = (1e-3, 5e-3)
"""[s] Pink's steps: 1 ms (a control rate) and pmp_pin's own 5 ms step."""


def pink_loop(model, tasks: dict, q0: np.ndarray, target, dt: float, steps: int):
    """Pink's reach from ``q0``, the loop alone timed: target update, ``solve_ik``, integration.

    Tasks and limits are built (untimed) before the loop; inside it, only the hand target's
    update, ``pink.solve_ik`` and ``integrate_inplace``, and a copy of q into a preallocated
    array (the metrics are computed afterwards from those q's, by :func:`pink_metrics`).

    Returns:
        The loop's wall time [s] and the configurations, shape (steps + 1, nq).
    """
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit

    configuration = pink.Configuration(model, model.createData(), q0.copy())
    for task in tasks.values():
        task.set_target_from_configuration(configuration)
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    hand_target = tasks["hand"].transform_target_to_world.copy()
    hand = tasks["hand"]
    qs = np.empty((steps + 1, model.nq))
    qs[0] = q0
    start = time.perf_counter()
    for k in range(steps):
        hand_target.translation = target.position((k + 1) * dt)
        hand.set_target(hand_target)
        velocity = pink.solve_ik(configuration, tasks.values(), dt, solver="daqp", limits=limits)
        configuration.integrate_inplace(velocity, dt)
        qs[k + 1] = configuration.q
    return time.perf_counter() - start, qs


def pink_metrics(scenario, qs: np.ndarray, times: np.ndarray, target, goal) -> dict:
    """Pink's reach metrics from its configurations, after the timed loop.

    The same measures as pmp_pin's metrics (:mod:`pmp_pin.metrics`), by the same code: the CoM
    margin from the scenario's balance field (``ComField.margins``: its support polygon), the
    joint-limit margin from its joint ranges (``JointRanges.min_margin``); the feet drift is the
    largest distance of a sole frame from where it started. At every one of Pink's steps
    (pmp_pin's at its recorded samples).
    """
    robot = scenario.robot
    model, data = robot.model, robot.model.createData()
    feet = [robot.frame_id(f) for f in scenario.feet]
    ee = robot.ee_frame_id
    n = len(qs)
    p_feet, p_ee, com = np.zeros((n, len(feet), 3)), np.zeros((n, 3)), np.zeros((n, 3))
    for k, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        p_feet[k] = [data.oMf[f].translation for f in feet]
        p_ee[k] = data.oMf[ee].translation
        com[k] = pin.centerOfMass(model, data, q, False)
    balance = next(f for f in scenario.composer.fields if isinstance(f, ComField))
    rom_margin, _ = scenario.ranges.min_margin(qs)
    lag = np.linalg.norm(p_ee - np.array([target.position(t) for t in times]), axis=1)
    return {
        "final_error_mm": 1000 * float(np.linalg.norm(p_ee[-1] - goal)),
        "max_tracking_lag_mm": 1000 * float(lag.max()),
        "feet_drift_mm": 1000 * float(np.linalg.norm(p_feet - p_feet[0], axis=2).max()),
        "com_margin_mm": 1000 * float(balance.margins(com).min()),
        "rom_margin_deg": float(np.degrees(rom_margin)),
    }


def bench_pink(fast_case: dict, repeat: int) -> dict:
    """The same Talos reach with Pink at 1 ms and at pmp_pin's 5 ms step, timed in this process.

    Pink's time is its bare loop (:func:`pink_loop`, best of ``repeat``); pmp_pin's is the whole
    default plan timed above (the start posture's relaxation, the integration, the inverse
    dynamics, the contact split, the feasibility and reach metrics). Pink starts from pmp_pin's
    relaxed start posture.
    """
    from pink.tasks import ComTask, FrameTask, PostureTask

    from pmp_pin.moving_target import MovingTarget

    scenario = fast_case["scenario"]
    robot = scenario.robot
    model = robot.model
    q0 = fast_case["plan"].trajectory.q[0].copy()  # the same (relaxed) start
    state = RobotState(robot).update(q0)
    p0 = state.frame_position(robot.ee_frame_id)
    goal = p0 + np.array([0.30, 0.0, 0.0])
    duration = 1.0
    target = MovingTarget(p0, goal, 0.0, duration)

    def tasks():
        out = {
            "hand": FrameTask(robot.end_effector, position_cost=1.0, orientation_cost=0.0),
            "com": ComTask(cost=1.0),
            "posture": PostureTask(cost=1e-3),
        }
        for f in scenario.feet:
            out[f] = FrameTask(f, position_cost=10.0, orientation_cost=10.0)
        return out

    out = {}
    for dt in PINK_STEPS_S:
        steps = round(duration / dt)
        pink_loop(model, tasks(), q0, target, dt, steps)  # untimed: first touches
        runs = [pink_loop(model, tasks(), q0, target, dt, steps) for _ in range(repeat)]
        seconds = min(s for s, _ in runs)
        qs = runs[-1][1]
        metrics = pink_metrics(scenario, qs, dt * np.arange(steps + 1), target, goal)
        out[f"pink_{round(1000 * dt)}ms"] = {
            "dt_s": dt,
            "seconds": seconds,
            "steps": steps,
            "speedup": seconds / fast_case["seconds"],
            **metrics,
        }
    ours = fast_case["plan"].metrics
    out["pmp_pin"] = {
        "dt_s": ours["dt_s"],
        "seconds": fast_case["seconds"],
        "steps": fast_case["steps"],
        "final_error_mm": 1000 * ours["final_error_m"],
        "max_tracking_lag_mm": 1000 * ours["max_tracking_lag_m"],
        "feet_drift_mm": 1000 * ours["foot_max_drift_m"],
        "com_margin_mm": 1000 * ours["com_min_margin_m"],
        "rom_margin_deg": float(np.degrees(ours["rom_min_margin_rad"])),
    }
    return out


VIEWER_CASES = (
    ("fig3", FIG3, ["adaptation=null"]),
    ("talos_forward", TALOS, ["variants=null"]),
    ("talos_low", TALOS, ["variants=null", "task.offset=[0.25,0.05,-0.55]", "task.duration=1.5"]),
)
"""The plans whose pages are measured: the planar Fig. 3 reach, Talos' forward and low reaches."""


def bench_viewer(repeat: int) -> dict:
    """The offline page of a plan: its size, compressed and not, and the time of one export.

    The time is the best of ``repeat`` exports in this process (meshcat imported, meshes read
    once before): what a re-export costs, not a fresh process's first one.
    """
    from pmp_pin.viewer import SceneData, export

    out = {}
    with tempfile.TemporaryDirectory(prefix="pmp_bench_view.") as tmp:
        for label, path, overrides in VIEWER_CASES:
            scenario = build_scenario(load_config(path, overrides))
            p = plan(scenario)
            robot = scenario.robot
            data = SceneData.from_trajectory(p.trajectory, robot.task_axes, scenario.support)
            page = Path(tmp) / f"{label}.html"
            seconds, report = best_time(lambda r=robot, d=data, f=page: export(r, d, f), repeat)
            plain = export(robot, data, Path(tmp) / f"{label}_plain.html", compress=False)
            out[label] = {
                "motion_s": float(p.trajectory.t[-1] - p.trajectory.t[0]),
                "frames": report.frames,
                "page_mb": report.size_bytes / 1e6,
                "page_uncompressed_mb": plain.size_bytes / 1e6,
                "export_s": seconds,
            }
    return out


PLAIN_REACH = ROOT / "benchmarks" / "plain_reach.py"


def _cli() -> list[str]:
    """The ``pmp-pin`` console script next to this interpreter, else ``python -m pmp_pin.cli``."""
    script = Path(sys.executable).with_name("pmp-pin")
    return [str(script)] if script.exists() else [sys.executable, "-m", "pmp_pin.cli"]


def _timed(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, float, str]:
    """Wall and CPU time [s] of a fresh process (its own and its children's CPU), and its output."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def bench_cold_cli(repeat: int) -> dict:
    """Fresh processes, interleaved: the plain script, ``pmp-pin run``, ``pmp-pin --help``.

    One untimed round first (numba's disk cache, Python's bytecode cache and the OS's file cache
    warm, as for a user's second run); then ``repeat`` rounds; medians. Python writes and reads
    its bytecode cache (``__pycache__/*.pyc``) as it does by default: ``PYTHONDONTWRITEBYTECODE``
    is removed from the processes' environment, and ``pmp_pin_run_no_bytecode`` times the same run
    with it set (every pmp_pin module compiled from source on each start; the packages installed
    by pip are compiled at install and are not affected).
    """
    out_root = Path(tempfile.mkdtemp(prefix="pmp_pin_cold_"))
    run_args = [*_cli(), "run", str(FIG3), "--no-html", "--no-plots", "--set", "adaptation=null"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    no_bytecode = {**env, "PYTHONDONTWRITEBYTECODE": "1"}
    cases = {
        "plain_script": (lambda i: [sys.executable, str(PLAIN_REACH)], env),
        "pmp_pin_run": (lambda i: [*run_args, "--out", str(out_root / f"run{i}")], env),
        "pmp_pin_help": (lambda i: [*_cli(), "--help"], env),
        "python_startup": (lambda i: [sys.executable, "-c", "pass"], env),
        "pmp_pin_run_no_bytecode": (
            lambda i: [*run_args, "--out", str(out_root / f"nobytecode{i}")],
            no_bytecode,
        ),
    }
    samples: dict[str, dict[str, list[float]]] = {k: {"wall": [], "cpu": []} for k in cases}
    outputs = {}
    for i in range(-1, repeat):
        for name, (cmd, case_env) in cases.items():
            wall, cpu, stdout = _timed(cmd(i), case_env)
            outputs[name] = stdout
            if i >= 0:
                samples[name]["wall"].append(wall)
                samples[name]["cpu"].append(cpu)
    result = {
        name: {
            "wall_s": statistics.median(v["wall"]),
            "cpu_s": statistics.median(v["cpu"]),
            "wall_samples_s": v["wall"],
        }
        for name, v in samples.items()
    }
    metrics = json.loads((out_root / "run0" / "metrics.json").read_text())
    plain = outputs["plain_script"].split()  # "final error X mm, Q_peak Y N m"
    result["repeat"] = repeat
    result["run_vs_plain_wall"] = result["pmp_pin_run"]["wall_s"] / result["plain_script"]["wall_s"]
    result["run_vs_plain_cpu"] = result["pmp_pin_run"]["cpu_s"] / result["plain_script"]["cpu_s"]
    result["plain_final_error_mm"] = float(plain[2])
    result["plain_q_peak_nm"] = float(plain[5])
    result["run_final_error_mm"] = 1000 * metrics["final_error_m"]
    result["run_q_peak_nm"] = metrics["q_peak_nm"]
    return result


def _cli_sweep(config: Path, out: Path, *args: str) -> float:
    """Wall time of ``pmp-pin sweep`` in a fresh process, start-up and figures included [s]."""
    import shutil
    import subprocess

    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "pmp_pin.cli", "sweep", str(config), "--out", str(out), *args],
        check=True,
        cwd=ROOT,
    )
    return time.perf_counter() - start


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished (reaped) child processes [s]."""
    import resource

    child = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + child.ru_utime + child.ru_stime


def _burn(n: int = 20_000_000) -> float:
    """Time of a pure-Python loop [s] (one core's worth of work)."""
    start = time.perf_counter()
    total = 0
    for i in range(n):
        total += i
    return time.perf_counter() - start


def parallel_capacity(workers: int) -> float:
    """How many cores' worth this machine gives now: ``workers x`` one loop's time over that of
    ``workers`` loops in parallel processes (``workers`` on an idle machine, 1 when the other cores
    are busy with other programs)."""
    import multiprocessing

    alone = _burn()
    ctx = multiprocessing.get_context("fork")
    start = time.perf_counter()
    with ctx.Pool(workers) as pool:
        pool.map(_burn, [20_000_000] * workers)
    return workers * alone / (time.perf_counter() - start)


def bench_sweep() -> dict:
    """The sweep targets: a 1000-target map, scaling, per-task overhead, adapted tasks, Dask."""
    import tempfile

    from pmp_pin.config import from_dict
    from pmp_pin.runner import run_scenario
    from pmp_pin.scenario import load_robot
    from pmp_pin.sweeps.driver import run_sweep
    from pmp_pin.sweeps.executors import available_cores
    from pmp_pin.sweeps.spec import expand

    cores = available_cores()
    tmp = Path(tempfile.mkdtemp(prefix="pmp_sweep_bench."))
    out: dict = {"machine": machine(), "cores": cores, "capacity": parallel_capacity(cores)}
    print("  1000-target map, pmp-pin sweep ...", flush=True)
    out["map_cli_s"] = _cli_sweep(SWEEP_MAP, tmp / "map", "--quiet")
    config = load_config(SWEEP_MAP)
    sweep = expand(config)
    n = len(sweep)
    # the same tasks in this process, without the sweep: what a loop over pmp_pin.run would cost
    robot = load_robot(config)
    raws = [sweep.raw(t) for t in sweep.tasks]
    run_scenario(build_scenario(from_dict(raws[0], path=config.path), robot), progress=False)

    def in_process():
        for raw in raws:
            run_scenario(build_scenario(from_dict(raw, path=config.path), robot), progress=False)

    def swept(cfg, workers):
        return lambda: run_sweep(cfg, executor="local", workers=workers)

    start_up = load_config(SWEEP_MAP, ["sweep.targets.n=[1, 1]"])
    print("  in one process, on 1 and 2 workers (best of 3, interleaved) ...", flush=True)
    best: dict[str, tuple[float, float]] = {}
    for _ in range(3):  # interleaved, so a burst of load elsewhere hits all of them alike
        for key, fn in (
            ("in_process", in_process),
            ("start_up_1", swept(start_up, 1)),
            ("workers_1", swept(config, 1)),
            ("workers_2", swept(config, 2)),
        ):
            wall, cpu = time.perf_counter(), _cpu_seconds()
            result = fn()
            wall = result.seconds if result is not None else time.perf_counter() - wall
            cpu = _cpu_seconds() - cpu  # a pool's workers are reaped at its end: their time counts
            old = best.get(key, (np.inf, np.inf))
            best[key] = (min(old[0], wall), min(old[1], cpu))
    for key, (wall, cpu) in best.items():
        out[f"{key}_s"] = wall
        out[f"{key}_cpu_s"] = cpu
    out["capacity_after"] = parallel_capacity(cores)
    out["scaling"] = out["workers_1_s"] / (2 * out["workers_2_s"])
    per_task = (out["workers_1_s"] - out["start_up_1_s"]) / (n - 1)
    out["per_task_ms"] = 1000 * per_task
    out["in_process_per_task_ms"] = 1000 * out["in_process_s"] / n
    out["overhead"] = per_task / (out["in_process_s"] / n) - 1
    # the same in CPU time (this process and the worker)
    out["per_task_cpu_ms"] = 1000 * (out["workers_1_cpu_s"] - out["start_up_1_cpu_s"]) / (n - 1)
    out["in_process_per_task_cpu_ms"] = 1000 * out["in_process_cpu_s"] / n
    out["overhead_cpu"] = out["per_task_cpu_ms"] / out["in_process_per_task_cpu_ms"] - 1
    print("  200 adapted tasks, pmp-pin sweep ...", flush=True)
    out["adapted_cli_s"] = _cli_sweep(SWEEP_ADAPTED, tmp / "adapted", "--quiet")
    out["adapted_tasks"] = len(expand(load_config(SWEEP_ADAPTED)))
    out["map_tasks"] = n
    # Dask last: its client leaves threads behind, after which local pools spawn instead of fork
    print("  Dask LocalCluster ...", flush=True)
    adapted = load_config(SWEEP_ADAPTED)
    local = run_sweep(adapted, executor="local", workers=2)
    dask = run_sweep(adapted, executor="dask", workers=2)
    dask_map = run_sweep(config, executor="dask", workers=2)
    out["adapted_local_s"] = local.seconds
    out["adapted_dask_s"] = dask.seconds
    out["adapted_dask_start_s"] = dask.start_seconds
    out["map_dask_s"] = dask_map.seconds
    out["map_dask_start_s"] = dask_map.start_seconds
    out["dask_ratio_adapted"] = out["adapted_dask_s"] / out["adapted_local_s"]
    out["dask_ratio_map"] = out["map_dask_s"] / out["workers_2_s"]
    # once the cluster is up (started and warmed): the tasks themselves
    out["dask_run_ratio_adapted"] = (dask.seconds - dask.start_seconds) / (
        local.seconds - local.start_seconds
    )
    out["dask_run_ratio_map"] = (dask_map.seconds - dask_map.start_seconds) / out["workers_2_s"]
    out["machine_after"] = machine()["load_average"]
    return out


def machine() -> dict:
    try:
        cpu = next(
            (
                line.split(":", 1)[1].strip()
                for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")
            ),
            platform.processor(),
        )
    except OSError:
        cpu = platform.processor()
    return {
        "cpu": cpu,
        "cores": len(os.sched_getaffinity(0)),
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "load_average": os.getloadavg(),
        "date": time.strftime("%Y-%m-%d %H:%M"),
    }


def targets(results: dict) -> list[str]:
    """The issue's targets beside this run's numbers."""
    p, a, t = results["planar"], results["adaptation"], results["talos"]
    k = results.get("pink")
    floors = [
        p["fast"]["ratio_to_floor"],
        a["one_core"]["ratio_to_floor"],
        t["fast"]["ratio_to_floor"],
    ]
    feet = t["fast"]["feet_drift_mm"]
    rows = [
        (
            "planar 1 s reach <= 10 ms",
            f"{1000 * p['fast']['seconds']:.1f} ms",
            p["fast"]["seconds"] <= 0.010,
        ),
        (
            "planar reach >= 20x the naive loop",
            f"{p['speedup_vs_reference']:.0f}x our (compiled) explicit Euler at 0.1 ms",
            p["speedup_vs_reference"] >= 20,
        ),
        (
            "full Fig. 3 adaptation <= 1 s",
            f"{a['all_cores']['seconds']:.2f} s",
            a["all_cores"]["seconds"] <= 1.0,
        ),
        (
            "Talos 1 s reach >= 20x faster than Pink",
            "not measured (no pink)"
            if k is None
            else f"{k['pink_5ms']['speedup']:.1f}x Pink at the same 5 ms step "
            f"({k['pink_1ms']['speedup']:.1f}x Pink at 1 ms); Pink's loop alone, our whole plan",
            k is not None and k["pink_5ms"]["speedup"] >= 20,
        ),
        (
            "every run within 3x of the kernel floor",
            f"planar {floors[0]:.1f}x, adaptation {floors[1]:.1f}x, Talos {floors[2]:.1f}x",
            max(floors) <= 3.0,
        ),
        (
            "hand path within 0.5 mm of the reference",
            f"{p['hand_path_vs_reference_mm']:.3f} mm (planar), "
            f"{t['hand_path_vs_reference_mm']:.3f} mm (Talos)",
            max(p["hand_path_vs_reference_mm"], t["hand_path_vs_reference_mm"]) <= 0.5,
        ),
        (
            "Q_peak within 1 % of the reference's",
            f"{p['q_peak_vs_reference_pct']:+.2f} % (planar), {t['q_peak_vs_reference_pct']:+.2f} % (Talos)",
            max(abs(p["q_peak_vs_reference_pct"]), abs(t["q_peak_vs_reference_pct"])) <= 1.0,
        ),
        (
            "final error <= 1 mm",
            f"{p['fast']['final_error_mm']:.3f} mm (planar), {t['fast']['final_error_mm']:.3f} mm (Talos)",
            max(p["fast"]["final_error_mm"], t["fast"]["final_error_mm"]) <= 1.0,
        ),
        ("feet drift <= 0.05 mm", f"{feet:.4f} mm (Talos, default anchors)", feet <= 0.05),
    ]
    e = results.get("execution")
    rows.append(
        (
            "executing a 1 s Talos plan at 1 ms (MuJoCo) <= 2 s",
            "not measured (no mujoco)" if e is None else f"{e['seconds']:.2f} s",
            e is not None and e["seconds"] <= 2.0,
        )
    )
    c = results.get("cold")
    if c is not None:
        rows += [
            (
                "cold `pmp-pin run` (planar, no page/figures) no slower than the plain script",
                f"{c['run_vs_plain_wall']:.2f}x its wall time, {c['run_vs_plain_cpu']:.2f}x its CPU",
                c["run_vs_plain_wall"] <= 1.0,
            ),
            (
                "`pmp-pin --help` <= 0.3 s",
                f"{c['pmp_pin_help']['wall_s']:.2f} s",
                c["pmp_pin_help"]["wall_s"] <= 0.3,
            ),
        ]
    if "feasibility" in results:
        fe = results["feasibility"]
        worst = max(f["added_ratio"] for f in fe.values())
        rows.append(
            (
                "feasibility metrics and QP contact split add <= 30 % to a Talos plan",
                ", ".join(f"+{100 * f['added_ratio']:.0f} % ({name})" for name, f in fe.items()),
                worst <= 0.30,
            )
        )
    sw = results.get("sweep")
    if sw is not None:
        rows += [
            (
                f"{sw['map_tasks']}-target planar map (no adaptation) <= 30 s on 2 cores, start-up included",
                f"{sw['map_cli_s']:.1f} s ({sw['cores']} cores)",
                sw["map_cli_s"] <= 30,
            ),
            (
                "sweep scaling 1 -> 2 workers >= 80 %",
                f"{100 * sw['scaling']:.0f} % (the machine gave "
                f"{min(sw.get('capacity', 2), sw.get('capacity_after', 2)):.1f} cores' worth)",
                sw["scaling"] >= 0.8,
            ),
            (
                "per-task overhead <= 20 % of the in-process plan",
                f"{100 * sw['overhead']:+.0f} % wall ({sw['per_task_ms']:.1f} vs "
                f"{sw['in_process_per_task_ms']:.1f} ms), "
                f"{100 * sw.get('overhead_cpu', float('nan')):+.0f} % CPU",
                max(sw["overhead"], sw.get("overhead_cpu", sw["overhead"])) <= 0.2,
            ),
            (
                f"{sw['adapted_tasks']} adapted tasks <= 2 min on 2 cores",
                f"{sw['adapted_cli_s']:.0f} s",
                sw["adapted_cli_s"] <= 120,
            ),
            (
                "Dask LocalCluster (2 workers) within 1.3x of the local pool",
                f"{sw['dask_ratio_adapted']:.2f}x (adapted sweep), {sw['dask_ratio_map']:.2f}x (map), "
                "the cluster's start included; once it is up "
                f"{sw.get('dask_run_ratio_adapted', float('nan')):.2f}x and "
                f"{sw.get('dask_run_ratio_map', float('nan')):.2f}x",
                max(sw["dask_ratio_adapted"], sw["dask_ratio_map"]) <= 1.3,
            ),
        ]
    c = results.get("collision")
    if c is not None:
        ratios = [r["ratio"] for r in c["cases"] if "self-collision" in r["case"]]
        rows.append(
            (
                "Talos plan with self-collision <= 3x without",
                ", ".join(f"{x:.2f}x" for x in ratios),
                max(ratios) <= 3.0,
            )
        )
    lines = ["## Targets", "", "| target | this run | |", "|---|---|---|"]
    lines += [f"| {name} | {value} | {'met' if ok else 'NOT met'} |" for name, value, ok in rows]
    return [*lines, ""]


def report(results: dict) -> str:
    p, a, t = results["planar"], results["adaptation"], results["talos"]
    mach = results["machine"]
    lines = [
        "# Performance",
        "",
        "Generated by `python benchmarks/run_benchmarks.py` (do not edit by hand). Every figure is",
        "measured in one run on the machine below; compare ratios, not seconds.",
        "",
        f"Machine: {mach['cpu']}, {mach['cores']} cores, Python {mach['python']}, Pinocchio "
        f"{mach['pinocchio']}, numpy {mach['numpy']}, load average "
        f"{', '.join(f'{x:.1f}' for x in mach['load_average'])}, {mach['date']}.",
        "",
        "Method: best of several wall-clock runs of one plan (relaxation, integration, inverse",
        "dynamics and metrics), after one untimed run. The *kernel floor* is the time of the",
        "Pinocchio calls a PMP plan needs, timed alone for the same number of steps and samples:",
        "per step `computeJointJacobians`, `updateFramePlacements`, `jacobianCenterOfMass`, one",
        "`getFrameJacobian` per frame the fields read, `integrate`; per sample `rnea`,",
        "`computeGeneralizedGravity` (and, for a floating base, the feet Jacobians). pmp_pin itself",
        "makes fewer of these calls (one CoM-Jacobian pass also gives the joint Jacobians, and its",
        "kernels form the frame Jacobians from them), so the ratio is the whole plan against a",
        "plain loop of Pinocchio's kinematics.",
        "",
        *targets(results),
        "## Planar 1 s reach (configs/paper/fig3.yaml, Cvec = 1)",
        "",
        "| integrator | steps | time [ms] | x kernel floor | final error [mm] |",
        "|---|---|---|---|---|",
        f"| reference: explicit Euler, 0.1 ms | {p['reference']['steps']} | "
        f"{1000 * p['reference']['seconds']:.1f} | {p['reference']['ratio_to_floor']:.1f} | "
        f"{p['reference']['final_error_mm']:.3f} |",
        f"| default: linearly-implicit, 5 ms | {p['fast']['steps']} | {1000 * p['fast']['seconds']:.1f} | "
        f"{p['fast']['ratio_to_floor']:.1f} | {p['fast']['final_error_mm']:.3f} |",
        "",
        f"Speed-up over the reference: **{p['speedup_vs_reference']:.0f}x**. Accuracy against the "
        f"reference: hand path within {p['hand_path_vs_reference_mm']:.3f} mm, Q_peak "
        f"{p['q_peak_nm']:.2f} vs {p['q_peak_reference_nm']:.2f} N m "
        f"({p['q_peak_vs_reference_pct']:+.2f} %).",
        "",
        "## Fig. 3 adaptation (finite-difference gradient)",
        "",
        f"The descent took {a['all_cores'].get('steps', 'n/a')} steps "
        "(`adaptation.steps: 15` is its most).",
        "",
        "The floor: the Pinocchio calls of the descent's plans (each at 2 x dt, the relaxation",
        "reused) and of the two full plans (the first and the adapted one), on one core.",
        "",
        "| processes | time [s] | plans | ms per plan | x kernel floor | Q_peak [N m] |",
        "|---|---|---|---|---|---|",
    ]
    for label, title in (("all_cores", f"{a['workers']} (default)"), ("one_core", "1")):
        r = a[label]
        lines.append(
            f"| {title} | {r['seconds']:.2f} | {r['evaluations']} | {r['ms_per_plan']:.1f} | "
            f"{r['ratio_to_floor']:.1f} | "
            f"{r['q_peak_initial_nm']:.1f} -> {r['q_peak_adapted_nm']:.1f} |"
        )
    lines += [
        "",
        f"{a['workers']} processes are {a['parallel_speedup']:.2f}x faster than one: the line "
        "search between two gradients is sequential, and a process pool's round trip costs about",
        "a millisecond against plans of 3 ms (the gradient's plans themselves run in parallel).",
        "",
        "## Talos 1 s reach (right hand +0.3 m forward, both soles held)",
        "",
        "Explicit Euler at 0.1 ms is only stable with soft foot anchors (2e3 N/m; the default",
        "3e5 N/m anchors need dt < 2 us): the accuracy comparison uses those anchors for both",
        "methods; the default row shows the drift with the default stiff anchors.",
        "",
        "| run | steps | time [ms] | x kernel floor | final error [mm] | feet drift [mm] |",
        "|---|---|---|---|---|---|",
    ]
    for key, title in (
        ("reference_soft_feet", "reference: Euler 0.1 ms, soft anchors"),
        ("fast_soft_feet", "implicit 5 ms, soft anchors"),
        ("fast", "default: implicit 5 ms, stiff anchors"),
    ):
        r = t[key]
        lines.append(
            f"| {title} | {r['steps']} | {1000 * r['seconds']:.1f} | {r['ratio_to_floor']:.1f} | "
            f"{r['final_error_mm']:.3f} | {r['feet_drift_mm']:.4f} |"
        )
    lines += [
        "",
        f"Speed-up of the default over the reference: **{t['speedup_vs_reference']:.0f}x**. "
        f"Implicit vs reference (same anchors): hand path within {t['hand_path_vs_reference_mm']:.3f} mm, "
        f"Q_peak {t['q_peak_vs_reference_pct']:+.2f} %.",
    ]
    if "execution" in results:
        e = results["execution"]
        lines += [
            "",
            "## The Talos plan executed in MuJoCo (1 ms step)",
            "",
            f"`execute_plan`: MuJoCo model built from the Pinocchio model, {e['steps']} steps of 1 ms "
            f"(0.2 s settling, the {e['plan_s']:.1f} s plan, 0.5 s hold), feed-forward + PD, "
            f"{e['contacts']} sole contact points, metrics. The floor: as many bare `mj_step` calls.",
            "",
            "| | time [s] | x mj_step floor |",
            "|---|---|---|",
            f"| execute_plan (all) | {e['seconds']:.3f} | {e['ratio_to_floor']:.1f} |",
            f"| of which the model build | {e['build_seconds']:.3f} | |",
            f"| of which the stepping loop | {e['loop_seconds']:.3f} | |",
            f"| bare mj_step x {e['steps']} | {e['mj_step_floor_s']:.3f} | 1.0 |",
        ]
    if "feasibility" in results:
        lines += [
            "",
            "## Dynamic feasibility on Talos (contact split in the wrench cones, metrics)",
            "",
            "`plan` shares each sample's ground wrench between the soles twice (the torques and",
            "their static part) and computes the feasibility metrics. Each part timed alone on",
            "the plan's data:",
            "",
            "| reach | plan [ms] | contact split [ms] | metrics [ms] | added to the rest | "
            "samples | infeasible samples |",
            "|---|---|---|---|---|---|---|",
        ]
        for name, f in results["feasibility"].items():
            lines.append(
                f"| {name} | {1000 * f['plan_s']:.1f} | {1000 * f['split_s']:.2f} | "
                f"{1000 * f['metrics_s']:.2f} | +{100 * f['added_ratio']:.0f} % | {f['samples']} | "
                f"{f['contact_infeasible_samples']} |"
            )
        lines += [
            "",
            "How the split solved its samples (both passes; `WrenchDistributor.counts`): in the",
            "cones by the closed form, on the last sample's active set (one linear solve certified",
            "by the QP's KKT conditions), or by DAQP where the active set changes:",
            "",
            "| reach | split samples | closed form | certified active set | DAQP solves |",
            "|---|---|---|---|---|",
        ]
        for name, f in results["feasibility"].items():
            c = f["split_counts"]
            lines.append(
                f"| {name} | {c['samples']} | {c['closed_form']} | {c['active_set']} | {c['qp']} |"
            )
    if "collision" in results:
        lines += [
            "",
            "## Self-collision and obstacles (Talos)",
            "",
            "The same plan with and without the distance field. The broad phase bounds every pair",
            "from below (bounding spheres, and the last exact distance minus how far the pair can",
            "have moved since) and leaves coal only the pairs that may be within their activation",
            "distance; the plan's metric (the smallest distance over the samples) is included.",
            "",
            "| plan | config | pairs | without [ms] | with [ms] | ratio | coal distances per step | min distance [mm] |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in results["collision"]["cases"]:
            lines.append(
                f"| {r['case']} | `{r['config']}` | {r['pairs']} | {1000 * r['seconds_without']:.1f} | "
                f"{1000 * r['seconds_with']:.1f} | {r['ratio']:.2f}x | {r['coal_per_step']:.1f} | "
                f"{r['min_distance_mm']:.1f} |"
            )
    if "pink" in results:
        lines += pink_report(results["pink"])
    if "viewer" in results:
        lines += [
            "",
            "## The offline page",
            "",
            "`scene.html` of a planned motion (no ghost, 50 frames/s): its size with the commands "
            "gzip-compressed (the default) and plain, and one export (best of a few in this "
            "process, meshcat imported and meshes read before).",
            "",
            "| plan | motion [s] | frames | page [MB] | plain [MB] | export [ms] |",
            "|---|---|---|---|---|---|",
        ]
        for name, v in results["viewer"].items():
            lines.append(
                f"| {name} | {v['motion_s']:.1f} | {v['frames']} | {v['page_mb']:.2f} | "
                f"{v['page_uncompressed_mb']:.2f} | {1000 * v['export_s']:.0f} |"
            )
    if "cold" in results:
        lines += cold_report(results["cold"])
    if "sweep" in results:
        lines += ["", *sweep_report(results["sweep"])]
    return "\n".join(lines) + "\n"


def pink_report(k: dict) -> list[str]:
    """The side-by-side with Pink, saying what each side's time includes."""
    ours = k["pmp_pin"]
    rows = [(f"Pink, {1000 * k[key]['dt_s']:.0f} ms", k[key]) for key in ("pink_1ms", "pink_5ms")]
    rows.append((f"pmp_pin, {1000 * ours['dt_s']:.0f} ms", ours))
    lines = [
        "",
        "## Side by side with Pink (same Talos reach, same start posture)",
        "",
        "Pink: right-hand frame task following the same minimum-jerk target (+0.3 m forward in",
        "1 s), both soles as frame tasks (cost 10), CoM task, posture task (1e-3), configuration",
        "and velocity limits, daqp; at 1 ms (1000 steps) and at pmp_pin's 5 ms step (200 steps),",
        "from pmp_pin's relaxed start posture.",
        "",
        "What each time includes. Pink: its loop alone (per step the hand target's update,",
        "`solve_ik`, `integrate_inplace` and a copy of q), best of several runs; building the",
        "tasks and limits is not timed, and its metrics are computed afterwards from the recorded",
        "q's, at every step. pmp_pin: the whole default plan above (relaxing the start posture,",
        "the integration, the RNEA torques, the contact split in the wrench cones, the feasibility",
        "and reach metrics), its metrics at its recorded samples. Both take the CoM margin from",
        "the same support polygon and the joint-limit margin from the same joint ranges; the feet",
        "drift is the largest distance of a sole frame from where it started (pmp_pin: from its",
        "anchor); the tracking lag is the largest hand distance to the moving target.",
        "",
        "| | time [ms] | steps | final error [mm] | tracking lag [mm] | feet drift [mm] | "
        "CoM margin [mm] | joint-limit margin [deg] | pmp_pin faster |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for title, r in rows:
        faster = f"{r['speedup']:.1f}x" if "speedup" in r else ""
        lines.append(
            f"| {title} | {1000 * r['seconds']:.1f} | {r['steps']} | {r['final_error_mm']:.3f} | "
            f"{r['max_tracking_lag_mm']:.2f} | {r['feet_drift_mm']:.4f} | "
            f"{r['com_margin_mm']:.1f} | {r['rom_margin_deg']:.2f} | {faster} |"
        )
    lines += [
        "",
        "Where Pink is better: its tasks are solved as a QP at every step, so it tracks the",
        "target without lag, any other task or limit adds without tuning a field, and it gives",
        "joint velocities directly for control. pmp_pin plans the whole motion offline as a",
        "lagging follower of the target, its feet are held by stiff springs, its limits are soft",
        "walls.",
    ]
    return lines


def cold_report(c: dict) -> list[str]:
    """The cold-start section of the page."""
    rows = [
        ("`python benchmarks/plain_reach.py`", "plain_script"),
        (
            "`pmp-pin run configs/paper/fig3.yaml --no-html --no-plots --set adaptation=null`",
            "pmp_pin_run",
        ),
        ("`pmp-pin --help`", "pmp_pin_help"),
        ("`python -c pass` (the interpreter alone)", "python_startup"),
        ("the same `pmp-pin run` with `PYTHONDONTWRITEBYTECODE=1`", "pmp_pin_run_no_bytecode"),
    ]
    lines = [
        "",
        "## Cold start: a planar reach as a fresh process",
        "",
        "The Fig. 3 reach without adaptation, from the command line, against the same reach as a",
        "plain numpy + Pinocchio script (`benchmarks/plain_reach.py`: the same three fields and",
        "constants, a relaxation of the start posture, explicit Euler at 0.1 ms, RNEA torques).",
        f"Fresh processes, interleaved, after one untimed round; medians of {c['repeat']} rounds.",
        "CPU time is the process's own (user + system): the machine is shared, so the wall time",
        "includes waiting for a core. Python keeps its bytecode cache as it does by default (this",
        "VM sets `PYTHONDONTWRITEBYTECODE=1`, which the benchmark removes; the last row keeps it",
        "set, so that each of pmp_pin's modules is compiled from source on every start: compare it",
        "with the second row).",
        "",
        "| command | wall [s] | CPU [s] |",
        "|---|---|---|",
    ]
    for title, key in rows:
        if key in c:
            lines.append(f"| {title} | {c[key]['wall_s']:.2f} | {c[key]['cpu_s']:.2f} |")
    lines += [
        "",
        f"`pmp-pin run` takes **{c['run_vs_plain_wall']:.2f}x** the plain script's wall time and "
        f"{c['run_vs_plain_cpu']:.2f}x its CPU time,",
        "and writes `metrics.json`, `trajectory.npz` and `config.yaml`. The same reach: final error "
        f"{c['run_final_error_mm']:.3f} mm,",
        f"Q_peak {c['run_q_peak_nm']:.1f} N m (plain script: {c['plain_final_error_mm']:.3f} mm, "
        f"{c['plain_q_peak_nm']:.1f} N m).",
        "",
        "Where a cold run's time goes: importing numba, pydantic and pmp_pin, and loading the",
        "cached kernels. numba's first-dispatch setup of its whole CPU target (its numpy, random",
        "and linear-algebra implementations, SciPy with them) is skipped for kernels found in the",
        "cache (`pmp_pin/numba_cache.py`: the same machine code, plans bit-identical). The cyclic",
        "garbage collector is paused while the command starts and what the start-up allocated is",
        "frozen (`cli._StartupGC`: ~200 collections, ~0.07 s, avoided), and the command exits",
        "without a final collection (`gc.freeze()`). `--help` and `inspect` import no kernels",
        "(`pmp_pin/__init__.py` imports its public names on first use).",
    ]
    return lines


def sweep_report(sw: dict) -> list[str]:
    """The sweeps' section of the report."""
    mach = sw["machine"]
    load = ", ".join(f"{x:.1f}" for x in mach["load_average"])
    after = ", ".join(f"{x:.1f}" for x in sw.get("machine_after", []))
    return [
        "## Sweeps (`pmp-pin sweep`, `pmp_pin.sweep`)",
        "",
        f"Measured {mach['date']} on {sw['cores']} cores, load average {load} at the start and "
        f"{after} at the end (other programs shared the cores: compare the ratios). The machine "
        f"gave {sw.get('capacity', float('nan')):.2f} cores' worth before the scaling runs and "
        f"{sw.get('capacity_after', float('nan')):.2f} after them ({sw['cores']} independent "
        "pure-Python loops in parallel processes against one alone): scaling cannot exceed it. "
        "The `pmp_pin.sweep` times run from the pool's start to the last row (the validation "
        "before it is not included).",
        "",
        "| sweep | executor | wall time [s] |",
        "|---|---|---|",
        f"| {sw['map_tasks']}-target map (`configs/sweeps/workspace.yaml`), `pmp-pin sweep` in a "
        f"new process: start-up, validation, table and figures included | local pool, "
        f"{sw['cores']} workers | {sw['map_cli_s']:.1f} |",
        f"| the same tasks, one process, no sweep (`run_scenario(build_scenario(...))` per task) | "
        f"- | {sw['in_process_s']:.1f} |",
        f"| the same tasks, `pmp_pin.sweep` | local pool, 1 worker | {sw['workers_1_s']:.1f} |",
        f"| the same tasks, `pmp_pin.sweep` | local pool, 2 workers | {sw['workers_2_s']:.1f} |",
        f"| the same tasks, `pmp_pin.sweep` | Dask LocalCluster, 2 workers (started by the call) | "
        f"{sw['map_dask_s']:.1f} |",
        f"| one task, `pmp_pin.sweep` (the pool's start-up and warm-up) | local pool, 1 worker | "
        f"{sw['start_up_1_s']:.2f} |",
        f"| {sw['adapted_tasks']} adapted tasks (`configs/sweeps/adapted.yaml`, at most 15 steps each), "
        f"`pmp-pin sweep` in a new process | local pool, {sw['cores']} workers | "
        f"{sw['adapted_cli_s']:.1f} |",
        f"| the same, `pmp_pin.sweep` | local pool, 2 workers | {sw['adapted_local_s']:.1f} |",
        f"| the same, `pmp_pin.sweep` | Dask LocalCluster, 2 workers | {sw['adapted_dask_s']:.1f} |",
        "",
        "The in-process loop, the one-task call and the 1- and 2-worker calls are each the best of "
        "3, interleaved. "
        f"Scaling from 1 to 2 workers: {100 * sw['scaling']:.0f} % (time with 1 / (2 x time with "
        f"2), both calls including the pool's start-up). Per-task overhead: "
        f"{sw['per_task_ms']:.2f} ms per task on one worker (the 1000-task call minus the one-task "
        f"call, over 999 tasks) against {sw['in_process_per_task_ms']:.2f} ms in this process: "
        f"{100 * sw['overhead']:+.0f} %; in CPU time (this process and the worker, less sensitive to other "
        f"programs on the cores than wall time) {sw.get('per_task_cpu_ms', float('nan')):.2f} "
        f"against {sw.get('in_process_per_task_cpu_ms', float('nan')):.2f} ms: "
        f"{100 * sw.get('overhead_cpu', float('nan')):+.0f} %. Dask: {sw['dask_ratio_adapted']:.2f}x "
        f"the local pool on the adapted sweep, {sw['dask_ratio_map']:.2f}x on the map, the "
        f"LocalCluster's start included ({sw.get('adapted_dask_start_s', float('nan')):.1f} and "
        f"{sw.get('map_dask_start_s', float('nan')):.1f} s: processes, imports, warm-up); once it "
        f"is up, {sw.get('dask_run_ratio_adapted', float('nan')):.2f}x and "
        f"{sw.get('dask_run_ratio_map', float('nan')):.2f}x.",
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--no-pink", action="store_true", help="skip the Pink side-by-side")
    parser.add_argument("--no-sweep", action="store_true", help="skip the sweeps")
    parser.add_argument(
        "--only",
        choices=["sweep"],
        help="run only this part; the others are kept from benchmarks/results.json",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "performance.md")
    parser.add_argument(
        "--render",
        action="store_true",
        help="no runs: render the page again from benchmarks/results.json",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="no runs: exit 1 when the page is not the rendering of benchmarks/results.json",
    )
    args = parser.parse_args(argv)
    repeat = 2 if args.quick else 5
    saved = ROOT / "benchmarks" / "results.json"
    if args.render or args.check:
        from tools.generated_page import write_or_check

        return write_or_check(
            args.out,
            report(json.loads(saved.read_text())),
            label="docs/performance.md",
            script="benchmarks/run_benchmarks.py --render",
            check=args.check,
        )
    if args.only == "sweep":
        results = json.loads(saved.read_text())
        print("sweeps ...", flush=True)
        results["sweep"] = bench_sweep()
    else:
        results = run_all(args, repeat)
    saved.write_text(json.dumps(results, indent=2, default=float) + "\n")  # first: keep the runs
    args.out.write_text(report(results))
    print(report(results))
    return 0


def run_all(args, repeat: int) -> dict:
    results = {"machine": machine()}
    print("planar reach ...", flush=True)
    planar = bench_planar(repeat)
    planar_fast = planar.pop("_fast_case")
    results["planar"] = planar
    print("fig3 adaptation ...", flush=True)
    results["adaptation"] = bench_adaptation(1 if args.quick else 2, planar_fast)
    print("talos reach ...", flush=True)
    talos = bench_talos(repeat)
    fast_case = talos.pop("_fast_case")
    results["talos"] = talos
    try:
        import mujoco  # noqa: F401
    except ImportError:
        print("mujoco not installed (pip install -e '.[sim]'): skipping the execution")
    else:
        print("talos execution in mujoco ...", flush=True)
        results["execution"] = bench_execution(repeat)
    print("talos feasibility ...", flush=True)
    results["feasibility"] = bench_feasibility(repeat)
    print("self-collision and obstacles ...", flush=True)
    results["collision"] = bench_collision(repeat)
    if not args.no_pink:
        try:
            import pink  # noqa: F401
        except ImportError:
            print("pink not installed (pip install -e '.[bench]'): skipping the side-by-side")
        else:
            print("pink ...", flush=True)
            results["pink"] = bench_pink(fast_case, max(1, repeat // 2))
    print("viewer pages ...", flush=True)
    results["viewer"] = bench_viewer(max(1, repeat // 2))
    print("cold start ...", flush=True)
    results["cold"] = bench_cold_cli(3 if args.quick else 9)
    if not args.no_sweep:
        print("sweeps ...", flush=True)
        results["sweep"] = bench_sweep()
    return results


if __name__ == "__main__":
    sys.exit(main())
