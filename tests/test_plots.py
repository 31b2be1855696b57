"""Figures of a run: the right files, non-empty PNGs, deterministic, readable with many joints."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from conftest import STANDING

from pmp_pin import plots
from pmp_pin.config import from_dict
from pmp_pin.output import write_run
from pmp_pin.runner import RunResult, run

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"
SINGLE = {"posture.png", "torques.png", "joints.png", "speed.png", "dynamics.png"}
ADAPTED = SINGLE | {"cvec.png", "qpeak.png"}


def planar_config(**extra) -> dict:
    raw = {
        "name": "plots",
        "robot": {
            "urdf": str(ROOT / "urdf" / "planar7.urdf"),
            "end_effector": "hand_tip",
            "task_axes": ["y", "z"],
            "posture": dict(STANDING),
        },
        "support": {"com_interval": [-0.05, 0.25], "com_frame": "pelvis_center"},
        "task": {"offset": [0.2, -0.2], "duration": 1.0},
        "integrator": {"method": "implicit", "dt": 0.01},
    }
    raw.update(extra)
    return raw


@pytest.fixture(scope="module")
def adapted_run():
    return run(from_dict(planar_config(adaptation={"steps": 2})), progress=False)


@pytest.fixture(scope="module")
def plain_run():
    return run(from_dict(planar_config(task={"offset": [0.0, -0.2], "load": 5.0})), progress=False)


def assert_pngs(paths, folder: Path, expected: set[str]) -> None:
    assert {p.name for p in paths} == expected
    assert {p.name for p in folder.iterdir()} == expected
    for p in paths:
        assert p.parent == folder
        data = p.read_bytes()
        assert data.startswith(PNG)
        assert len(data) > 10_000, p.name


def test_adapted_run_gets_all_six_figures(adapted_run, tmp_path):
    assert adapted_run.adaptation is not None
    paths = plots.write_figures(adapted_run, tmp_path / "figures")
    assert_pngs(paths, tmp_path / "figures", ADAPTED)
    assert [p.name for p in paths][:4] == ["posture.png", "torques.png", "joints.png", "speed.png"]


def test_run_without_adaptation_has_no_cvec_or_qpeak_figure(plain_run, tmp_path):
    assert plain_run.adaptation is None and plain_run.initial is None
    paths = plots.write_figures(plain_run, tmp_path)
    assert_pngs(paths, tmp_path, SINGLE)


def test_figures_are_deterministic(adapted_run, tmp_path):
    for make in (plots.posture_figure, plots.cvec_figure):
        a = plots._save(make(adapted_run), tmp_path / "a.png").read_bytes()
        b = plots._save(make(adapted_run), tmp_path / "b.png").read_bytes()
        assert a == b, make.__name__


def test_run_folder_holds_the_figures(plain_run, tmp_path):
    folder = write_run(plain_run, tmp_path / "run", html=False)
    assert {p.name for p in (folder / "figures").iterdir()} == SINGLE


def test_suite_gets_comparison_figures(adapted_run, plain_run, tmp_path):
    suite = RunResult(
        "suite",
        adapted_run.config,
        {},
        variants={"adapted": adapted_run, "plain": plain_run},
    )
    paths = plots.write_figures(suite, tmp_path)
    expected = {"postures.png", "torques.png", "cvec.png", "qpeak.png", "speed.png"}
    assert_pngs(paths, tmp_path, expected)


def test_minimum_jerk_bell_peaks_at_half_time():
    t = np.linspace(0.0, 1.2, 1201)
    speed = plots.minimum_jerk_speed(t, 0.43, 1.0)
    assert speed[0] == 0.0 and speed[-1] == 0.0
    assert t[np.argmax(speed)] == pytest.approx(0.5)
    assert speed.max() == pytest.approx(1.875 * 0.43 / 1.0)
    assert np.trapezoid(speed, t) == pytest.approx(0.43, rel=1e-4)


def test_only_the_largest_joints_get_colours():
    names = [f"j{i}" for i in range(28)]
    peaks = np.arange(28.0)[::-1]  # j0 largest
    shown = plots._salient(names, peaks, 10)
    assert shown == list(range(10))
    assert plots._salient(names[:7], peaks[:7], 10) == list(range(7))


def test_floating_base_robot_is_drawn_in_three_views(tmp_path):
    raw = {
        "name": "talos_plots",
        "robot": {
            "example_robot_data": "talos",
            "end_effector": "gripper_right_base_link",
            "locked_joints": [
                "gripper_left_joint",
                "gripper_right_joint",
                "head_1_joint",
                "head_2_joint",
            ],
        },
        "support": {"feet": ["left_sole_link", "right_sole_link"]},
        "task": {"offset": [0.15, 0.0, -0.1], "duration": 1.0},
        "integrator": {"method": "implicit", "dt": 0.01},
    }
    result = run(from_dict(raw), progress=False)
    assert result.scenario.robot.floating_base
    fig = plots.posture_figure(result)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("sagittal" in t for t in titles)
    assert any("frontal" in t for t in titles)
    assert any("top view" in t for t in titles)
    plots._save(fig, tmp_path / "posture.png")
    torques = plots.torques_figure(result)
    labels = torques.axes[0].get_legend_handles_labels()[1]
    labels += torques.axes[1].get_legend_handles_labels()[1]
    assert any(label.startswith("other ") for label in labels)
    assert len(set(labels)) <= plots.MAX_LINES + 2
    joints = plots.joints_figure(result)
    assert sum(ax.get_visible() and ax.get_title() != "" for ax in joints.axes) == min(
        result.scenario.robot.n_actuated, plots.MAX_JOINT_PANELS
    )
    plots._save(joints, tmp_path / "joints.png")
    assert (tmp_path / "joints.png").stat().st_size > 10_000


def test_dynamics_figure_draws_each_series_against_its_limit(adapted_run):
    fig = plots.dynamics_figure(adapted_run)
    axes = fig.axes
    assert len(axes) == 8  # 4 rows x (default, adapted)
    for col, plan in enumerate((adapted_run.initial, adapted_run.plan)):
        margin, friction, normal, effort = axes[col::2]
        dyn = plan.dynamics

        def limits(ax):
            return {
                round(float(line.get_ydata()[0]), 6)
                for line in ax.get_lines()
                if len(set(line.get_ydata())) == 1
            }

        assert 0.0 in limits(margin) and dyn.friction in limits(friction)
        assert 0.0 in limits(normal) and 1.0 in limits(effort)
        # the plotted margin is the metric's series [mm]
        drawn = margin.get_lines()[0].get_ydata()
        np.testing.assert_allclose(np.nanmin(drawn), 1000 * plan.metrics["zmp_min_margin_m"])
