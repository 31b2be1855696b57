"""Figures of a run: the right files, non-empty PNGs, deterministic, readable with many joints."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from conftest import STANDING, TALOS_ROBOT
from matplotlib.backends.backend_agg import FigureCanvasAgg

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


TALOS = {
    "name": "talos_plots",
    "robot": TALOS_ROBOT,
    "support": {"feet": ["left_sole_link", "right_sole_link"]},
    "task": {"offset": [0.15, 0.0, -0.1], "duration": 1.0},
    "integrator": {"method": "implicit", "dt": 0.01},
}


@pytest.fixture(scope="module")
def talos_suite():
    """Two Talos reaches whose largest joints differ (the second bends the legs)."""
    config = from_dict(
        {
            **TALOS,
            "variants": [
                {"name": "forward"},
                {"name": "low", "task": {"offset": [0.2, 0.05, -0.45], "duration": 1.5}},
            ],
        }
    )
    return run(config, progress=False)


def test_floating_base_robot_is_drawn_in_three_views(talos_suite, tmp_path):
    result = talos_suite.variants["forward"]
    assert result.scenario.robot.floating_base
    fig = plots.posture_figure(result)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("sagittal" in t for t in titles)
    assert any("frontal" in t for t in titles)
    assert any("top view" in t for t in titles)
    plots._save(fig, tmp_path / "posture.png")
    torques = plots.torques_figure(result)
    labels = [t.get_text() for t in torques.legends[0].get_texts()]
    assert any(label.startswith("other ") for label in labels)
    assert len(set(labels)) <= plots.MAX_LINES + 1
    joints = plots.joints_figure(result)
    panels = [ax for ax in joints.axes if ax.get_visible() and ax.get_title() != ""]
    robot = result.scenario.robot
    q = result.trajectory.q
    spans = {
        robot.model.names[j]: np.degrees(np.ptp(q[:, robot.model.joints[j].idx_q]))
        for j in robot.actuated_joint_ids
    }
    moving = [n for n, span in spans.items() if span >= plots.MIN_PANEL_SPAN["deg"]]
    assert len(panels) == min(len(moving), plots.MAX_JOINT_PANELS)
    assert {ax.get_title() for ax in panels} <= set(moving)  # the joints that move most
    plots._save(joints, tmp_path / "joints.png")
    assert (tmp_path / "joints.png").stat().st_size > 10_000


# ---------------------------------------------------------------------- legends tell the truth
def _written_figures(result, folder, monkeypatch) -> dict:
    """Every figure ``write_figures`` saves for ``result``, by file name."""
    figures = {}
    save = plots._save

    def keep(fig, path):
        figures[Path(path).name] = fig
        return save(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    plots.write_figures(result, folder)
    monkeypatch.setattr(plots, "_save", save)
    return figures


def _look(artist) -> tuple:
    """What a reader matches a line to its legend entry by: colour, style, marker, width."""
    from matplotlib.colors import to_rgba

    if hasattr(artist, "get_segments"):  # a LineCollection (the legend draws it as a line)
        color, style, marker, face = artist.get_colors()[0], "-", "None", "none"
        width = float(artist.get_linewidths()[0])
        dashes = artist.get_linestyles()[0]
        style = "-" if dashes[1] is None else "--"
    else:
        color, marker = artist.get_color(), artist.get_marker()
        face = artist.get_markerfacecolor()
        width = float(artist.get_linewidth()) if artist.get_linestyle() != "None" else 0.0
        style = {"-": "-", "solid": "-"}.get(artist.get_linestyle(), artist.get_linestyle())
        style = "--" if style in ("--", "dashed") else style
    face = (
        "none"
        if isinstance(face, str) and face.lower() == "none"
        else tuple(np.round(to_rgba(face), 3))
    )
    return tuple(np.round(to_rgba(color), 3)), style, str(marker), face, round(width, 2)


def _drawn(ax) -> list:
    return [*ax.lines, *[c for c in ax.collections if hasattr(c, "get_segments")]]


def _visible_label(artist) -> str | None:
    label = artist.get_label()
    return None if not label or label.startswith("_") else label


def _series(results) -> dict[str, list[np.ndarray]]:
    """Every series a line labelled with a joint or foot name may hold, by that name."""
    out: dict[str, list[np.ndarray]] = {}
    for r in results:
        for p in (r.initial, r.plan):
            if p is None:
                continue
            tq = p.torques
            for j, name in enumerate(tq.names):
                out.setdefault(name, []).extend([tq.tau[:, j], tq.tau[:, j] - tq.tau_static[:, j]])
            dyn = p.dynamics
            if dyn is not None and dyn.effort_ratio is not None:
                for j, name in enumerate(dyn.effort_names):
                    out.setdefault(name, []).append(dyn.effort_ratio[:, j])
            if dyn is not None and dyn.feet_friction_ratio:
                for name, ratio in dyn.feet_friction_ratio.items():
                    out.setdefault(name, []).append(ratio)
                for name, force in dyn.feet_normal_force.items():
                    out.setdefault(name, []).append(force)
    return out


def assert_legends_tell_the_truth(figures: dict, results: list) -> int:
    """Each legend entry's look names only lines that carry its label, and a line labelled with a
    joint (or foot) holds that joint's data; returns the lines checked against their data."""
    series = _series(results)
    checked = 0
    for file, fig in figures.items():
        legends = [(leg, fig.axes) for leg in fig.legends]
        legends += [(ax.get_legend(), [ax]) for ax in fig.axes if ax.get_legend() is not None]
        for legend, scope in legends:
            for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
                text = text.get_text()
                if handle is None or not hasattr(handle, "get_color"):
                    continue  # a patch (bars, fills): not a line
                if handle.get_linewidth() == 0 and handle.get_marker() in ("None", "", None):
                    continue  # a text-only note
                look = _look(handle)
                for ax in scope:
                    for line in _drawn(ax):
                        label = _visible_label(line)
                        if label is None or _look(line) != look:
                            continue
                        assert text == label or text.startswith(label + " "), (
                            f"{file}: the legend says {text!r} for a line holding {label!r}"
                        )
        for ax in fig.axes:
            for line in ax.lines:
                label = _visible_label(line)
                if label in series:
                    y = np.asarray(line.get_ydata(), dtype=float)
                    assert any(
                        len(c) == len(y) and np.allclose(c, y, atol=1e-9, equal_nan=True)
                        for c in series[label]
                    ), f"{file}: the line labelled {label!r} does not hold {label}'s data"
                    checked += 1
    return checked


def _joint_panels_hold_their_joint(figure, result) -> int:
    """In ``joints.png`` each panel's lines are its joint's angle in each plan (by label)."""
    robot = result.scenario.robot
    plans = {c.label: c.plan for c in plots._curves(result)}
    checked = 0
    for ax in figure.axes:
        name = ax.get_title()
        if not ax.get_visible() or name not in robot.actuated_joint_names:
            continue
        joint = robot.model.joints[robot.joint_id(name)]
        for line in ax.lines:
            label = _visible_label(line)
            if label is None:
                continue
            angle = np.degrees(plans[label].trajectory.q[:, joint.idx_q])
            np.testing.assert_allclose(line.get_ydata(), angle, atol=1e-9, err_msg=label)
            checked += 1
    return checked


def test_every_legend_names_the_data_of_its_lines(
    adapted_run, plain_run, talos_suite, tmp_path, monkeypatch
):
    planar_suite = RunResult(
        "suite", adapted_run.config, {}, variants={"adapted": adapted_run, "plain": plain_run}
    )
    plain_suite = RunResult(
        "plain", plain_run.config, {}, variants={"a": plain_run, "b": plain_run}
    )
    cases = [
        (adapted_run, [adapted_run]),
        (plain_run, [plain_run]),
        (planar_suite, [adapted_run, plain_run]),
        (plain_suite, [plain_run]),
        (talos_suite, list(talos_suite.variants.values())),
        *[(r, [r]) for r in talos_suite.variants.values()],
    ]
    checked = 0
    for k, (result, results) in enumerate(cases):
        figures = _written_figures(result, tmp_path / str(k), monkeypatch)
        checked += assert_legends_tell_the_truth(figures, results)
        if "joints.png" in figures:
            checked += _joint_panels_hold_their_joint(figures["joints.png"], result)
    assert checked > 100  # the joints' lines of every torques, dynamics and joints figure


def test_the_suite_torques_share_one_colour_per_joint(talos_suite):
    fig = plots.suite_torques_figure(talos_suite.variants)
    colour = {}
    for ax in fig.axes:
        for line in ax.lines:
            label = _visible_label(line)
            if label and label != "Q_peak":
                colour.setdefault(label, line.get_color())
                assert line.get_color() == colour[label], label
    # each variant's largest joint has a colour (the low reach's is a leg joint)
    for r in talos_suite.variants.values():
        assert r.torques.peak_joint in colour


def test_notes_do_not_hide_the_peak_they_describe(talos_suite, adapted_run):
    for fig in (
        plots.torques_figure(adapted_run),
        plots.suite_torques_figure(talos_suite.variants),
    ):
        FigureCanvasAgg(fig).draw()
        renderer = fig.canvas.get_renderer()
        stars = 0
        for ax in fig.axes:
            legend = ax.get_legend()
            for line in ax.lines:
                if line.get_label() != "Q_peak":
                    continue
                x, y = line.get_xdata()[0], line.get_ydata()[0]
                point = ax.transData.transform((x, y))
                box = legend.get_window_extent(renderer)
                assert not box.contains(*point), ax.get_title()
                stars += 1
        assert stars >= 2


def test_qpeak_legends_hide_no_step(adapted_run):
    fig = plots.qpeak_figure(adapted_run)
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        box = ax.get_legend().get_window_extent(renderer)
        for line in ax.lines:
            for x, y in zip(line.get_xdata(), line.get_ydata(), strict=True):
                assert not box.contains(*ax.transData.transform((x, y))), line.get_label()


def test_cvec_figure_counts_steps_as_the_command_line_and_joins_no_joints(adapted_run):
    fig = plots.cvec_figure(adapted_run)
    ax = fig.axes[0]
    steps = adapted_run.metrics["adaptation_steps"]
    labels = [line.get_label() for line in ax.lines]
    assert any(f"{steps} adaptation steps" in t or f"of {steps} steps" in t for t in labels)
    assert all(line.get_linestyle() == "None" for line in ax.lines)  # categories: markers only
    m = adapted_run.metrics
    assert f"{m['q_peak_initial_nm']:.1f} -> {m['q_peak_adapted_nm']:.1f} N m" in ax.get_title()


def test_a_suite_without_adaptation_says_so(plain_run):
    fig = plots.suite_qpeak_figure({"a": plain_run, "b": plain_run})
    ax = fig.axes[0]
    assert "adaptation" not in ax.get_title() and ax.get_legend() is None
    parts = fig.axes[1].get_legend()
    assert all("adapted" not in t.get_text() for t in parts.get_texts())


def test_the_moving_target_is_drawn_over_the_hand_path(adapted_run):
    fig = plots.posture_figure(adapted_run)
    for ax in fig.axes:
        lines = {line.get_label(): line for line in ax.lines}
        target = next(v for k, v in lines.items() if k.startswith("moving target"))
        assert target.get_zorder() > lines["hand path"].get_zorder()
        assert target.get_linestyle() == "None" and target.get_marker() == "o"


def test_the_posture_figure_draws_the_configured_posture_when_relaxed(adapted_run):
    relax = adapted_run.trajectory.relaxation
    assert relax.max_joint_change_deg > 2
    fig = plots.posture_figure(adapted_run)
    labels = [c.get_label() for ax in fig.axes for c in ax.collections]
    assert "configured posture (robot.posture)" in labels and "start posture (relaxed)" in labels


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
