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
2. the full Fig. 3 adaptation (15 steps), on all cores and on one;
3. a 1 s Talos reach (right hand +0.3 m forward, both soles held): implicit against the reference
   (explicit Euler needs soft foot anchors to be stable at 0.1 ms, so both are also run with the
   reference's 2e3 N/m anchors), and the default (stiff anchors) for the feet drift;
4. the same Talos reach with Pink (pin-pink + daqp, ``pip install -e ".[bench]"``): feet, CoM and
   posture tasks, configuration and velocity limits, dt = 1 ms, 1000 steps; hand error, feet drift,
   CoM margin and joint-limit margin for both;
5. Talos plans with the self-collision field against the same plans without it (the forward reach
   and the reach across the body of ``configs/humanoids/talos_self_collision.yaml``), and the
   table reach with its obstacle against the same reach without it: the ratio of their times and
   how many exact (coal) distances the broad phase leaves per step.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pmp_pin.config import load_config  # noqa: E402
from pmp_pin.runner import plan, run  # noqa: E402
from pmp_pin.scenario import build_scenario  # noqa: E402
from pmp_pin.soles import sole_outline, support_polygon  # noqa: E402
from pmp_pin.state import RobotState  # noqa: E402

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
TALOS = ROOT / "configs" / "humanoids" / "talos_reach.yaml"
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


def bench_pink(fast_case: dict, repeat: int) -> dict:
    """The same Talos reach with Pink, timed in this process."""
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit
    from pink.tasks import ComTask, FrameTask, PostureTask

    from pmp_pin.moving_target import MovingTarget

    scenario = fast_case["scenario"]
    robot = scenario.robot
    model = robot.model
    feet = scenario.feet
    q0 = fast_case["plan"].trajectory.q[0].copy()  # the same (relaxed) start
    state = RobotState(robot).update(q0)
    outlines = {f: sole_outline(robot, f) for f in feet}
    support = support_polygon(state, feet, outlines)
    hand = robot.end_effector
    p0 = state.frame_position(robot.ee_frame_id)
    goal = p0 + np.array([0.30, 0.0, 0.0])
    target = MovingTarget(p0, goal, 0.0, 1.0)
    foot0 = {f: state.frame_position(robot.frame_id(f)) for f in feet}
    ranges = scenario.ranges
    dt, steps = 1e-3, 1000

    def solve():
        data = model.createData()
        configuration = pink.Configuration(model, data, q0.copy())
        tasks = {
            "hand": FrameTask(hand, position_cost=1.0, orientation_cost=0.0),
            "com": ComTask(cost=1.0),
            "posture": PostureTask(cost=1e-3),
        }
        for f in feet:
            tasks[f] = FrameTask(f, position_cost=10.0, orientation_cost=10.0)
        for task in tasks.values():
            task.set_target_from_configuration(configuration)
        limits = [ConfigurationLimit(model), VelocityLimit(model)]
        drift, com_margin, rom_margin = 0.0, np.inf, np.inf
        hand_target = tasks["hand"].transform_target_to_world.copy()
        for k in range(steps):
            t = (k + 1) * dt
            hand_target.translation = target.position(t)
            tasks["hand"].set_target(hand_target)
            velocity = pink.solve_ik(
                configuration, tasks.values(), dt, solver="daqp", limits=limits
            )
            configuration.integrate_inplace(velocity, dt)
            q = configuration.q
            st = state.update(q)
            drift = max(
                drift,
                max(np.linalg.norm(st.frame_position(robot.frame_id(f)) - foot0[f]) for f in feet),
            )
            com_margin = min(com_margin, float(support.signed_distance(st.com[:2])))
            rom_margin = min(rom_margin, float(ranges.margins(q).min()))
        final = np.linalg.norm(
            state.update(configuration.q).frame_position(robot.ee_frame_id) - goal
        )
        return {
            "final_error_mm": 1000 * final,
            "feet_drift_mm": 1000 * drift,
            "com_margin_mm": 1000 * com_margin,
            "rom_margin_deg": float(np.degrees(rom_margin)),
        }

    seconds, pink_metrics = best_time(solve, repeat)
    ours = fast_case["plan"].metrics
    return {
        "pink": {"seconds": seconds, "steps": steps, **pink_metrics},
        "pmp_pin": {
            "seconds": fast_case["seconds"],
            "steps": fast_case["steps"],
            "final_error_mm": 1000 * ours["final_error_m"],
            "feet_drift_mm": 1000 * ours["foot_max_drift_m"],
            "com_margin_mm": 1000 * ours["com_min_margin_m"],
            "rom_margin_deg": float(np.degrees(ours["rom_min_margin_rad"])),
        },
        "speedup": seconds / fast_case["seconds"],
    }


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
            "not measured (no pink)" if k is None else f"{k['speedup']:.1f}x",
            k is not None and k["speedup"] >= 20,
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
        "## Fig. 3 adaptation (15 steps, finite-difference gradient)",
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
        k = results["pink"]
        pk, ours = k["pink"], k["pmp_pin"]
        lines += [
            "",
            "## Side by side with Pink (same Talos reach, same start posture)",
            "",
            "Pink: right-hand frame task following the same minimum-jerk target, both soles as frame",
            "tasks (cost 10), CoM task, posture task (1e-3), configuration and velocity limits, daqp,",
            "dt = 1 ms, 1000 steps. pmp_pin: the default run above.",
            "",
            "| | time [ms] | steps | final error [mm] | feet drift [mm] | CoM margin [mm] | joint-limit margin [deg] |",
            "|---|---|---|---|---|---|---|",
            f"| Pink | {1000 * pk['seconds']:.1f} | {pk['steps']} | {pk['final_error_mm']:.3f} | "
            f"{pk['feet_drift_mm']:.4f} | {pk['com_margin_mm']:.1f} | {pk['rom_margin_deg']:.2f} |",
            f"| pmp_pin | {1000 * ours['seconds']:.1f} | {ours['steps']} | {ours['final_error_mm']:.3f} | "
            f"{ours['feet_drift_mm']:.4f} | {ours['com_margin_mm']:.1f} | {ours['rom_margin_deg']:.2f} |",
            "",
            f"pmp_pin is **{k['speedup']:.1f}x** faster here. Where Pink is better: its tasks are",
            "exact constraints of a QP solved every millisecond (the feet do not drift at all when the",
            "QP is feasible, and any other task or limit adds without tuning a field), and it gives",
            "joint velocities directly for control; pmp_pin plans the whole motion offline, its feet",
            "are held by stiff springs (a drift of micrometres), and its limits are soft walls.",
        ]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--no-pink", action="store_true", help="skip the Pink side-by-side")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "performance.md")
    args = parser.parse_args(argv)
    repeat = 2 if args.quick else 5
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
    args.out.write_text(report(results))
    (ROOT / "benchmarks" / "results.json").write_text(
        json.dumps(results, indent=2, default=float) + "\n"
    )
    print(report(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
