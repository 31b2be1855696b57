"""The engine asks its fields, not their classes: a user field's hooks reach the run's results.

A :class:`pmp_pin.Field` written here (not a built-in) records its frame, measures a series over
the plan, reports a metric and names itself in ``limiting``, and the planner, the runner and
inverse dynamics take all of it without an edit; the built-in fields answer the same hooks.
"""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pmp_pin as pp
from pmp_pin.config import load_config
from pmp_pin.errors import TaskError
from pmp_pin.fields.base import Field, Samples
from pmp_pin.runner import plan
from pmp_pin.scenario import build_scenario

ROOT = Path(__file__).resolve().parents[1]
FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"


class Leash(Field):
    """A spring holding the end-effector at its start along the task axes: ``F = -K (p - p0)``.

    A user field: it implements :meth:`accumulate` and :meth:`potential` and the plan hooks,
    nothing else, and no engine module knows its class.
    """

    symmetric_stiffness = True

    def __init__(self, robot: pp.Robot, stiffness: float, *, refuse_start: bool = False):
        self.name = "leash"
        self.frame_id = robot.ee_frame_id
        self.rows = list(robot.task_axes)
        self.stiffness = stiffness
        self.refuse_start = refuse_start
        self.p0: np.ndarray | None = None

    def start(self, state, t0):
        if self.p0 is None:
            self.p0 = state.view_translation(self.frame_id).copy()

    def _error(self, state) -> np.ndarray:
        assert self.p0 is not None
        return (state.view_translation(self.frame_id) - self.p0)[self.rows]

    def accumulate(self, state, t, tau, stiffness=None):
        jac = state.frame_jacobian(self.frame_id)[:3][self.rows]
        tau -= self.stiffness * (jac.T @ self._error(state))
        if stiffness is not None:
            stiffness += self.stiffness * (jac.T @ jac)

    def potential(self, state, t):
        e = self._error(state)
        return 0.5 * self.stiffness * float(e @ e)

    # The hooks.
    def check_start(self, state):
        if self.refuse_start:
            raise TaskError("the leash refuses this start", key="fields.leash")

    def recorded_frames(self):
        return (self.frame_id,)

    def sample_series(self, samples: Samples):
        assert self.p0 is not None
        stretch = samples.positions[:, 0] - self.p0
        return {"leash_stretch": np.linalg.norm(stretch[:, self.rows], axis=1)}

    def plan_metrics(self, trajectory, state):
        return {"leash_max_stretch_m": float(trajectory.series["leash_stretch"].max())}

    def limit_label(self, state, t, pull):
        return "leash:hand"


def leashed(stiffness: float, **kwargs):
    """The Fig. 3 scenario with a leash on the hand."""
    sc = build_scenario(load_config(FIG3))
    comp = sc.composer
    leash = Leash(sc.robot, stiffness, **kwargs)
    composer = pp.Composer(sc.robot, [*comp.fields, leash], comp.compliance)
    return dataclasses.replace(sc, composer=composer), leash


def test_a_user_field_limits_the_reach_and_reports_its_metric():
    """The leash stops the hand where it balances the saturated pull, and says so.

    The focal pull saturates at ``max_force`` (100 N) beyond 5 cm of error, so the hand stops
    where ``K_leash x = F_max``: ``x = 100 / 1000 = 0.1 m`` from the start (the range walls and
    the CoM walls, far from their limits, add little), and ``limiting`` names the leash.
    """
    sc, leash = leashed(1000.0)
    p = plan(sc)
    traj, m = p.trajectory, p.metrics
    focal = sc.composer.fields[0]
    assert focal.name == "focal" and focal.max_force == 100.0
    x = float(np.linalg.norm(traj.p_ee[-1] - traj.start))
    assert x == pytest.approx(100.0 / leash.stiffness, abs=1e-4)  # measured: 1.2e-5 m
    assert not m["reached"]
    assert m["final_error_m"] == pytest.approx(m["distance_m"] - x, abs=1e-6)  # on the line
    assert m["limiting"] == "leash:hand"
    # Its series and its metric, measured from the recorded frame.
    stretch = traj.series["leash_stretch"]
    assert stretch.shape == traj.t.shape
    expected = np.linalg.norm(traj.p_ee - leash.p0[leash.rows], axis=1)  # anchored before relaxing
    np.testing.assert_allclose(stretch, expected, rtol=0, atol=1e-12)
    assert m["leash_max_stretch_m"] == pytest.approx(float(expected.max()), abs=1e-12)
    # The built-in fields kept theirs.
    assert traj.com_margin is traj.series["com_margin"]
    assert m["com_min_margin_m"] == pytest.approx(float(traj.com_margin.min()))


def test_a_weak_user_field_limits_by_its_share_of_the_pull():
    """Unsaturated, the two springs share the distance: ``e = K_l d / (K_e + K_l)``.

    20 N/m against the focal's 2000 N/m leaves 4.3 mm of the 0.43 m: a miss the leash names.
    A 2 N/m leash leaves 0.43 mm, within the 1 mm tolerance: the reach arrives and ``limiting``
    is the plan's own (its dynamic feasibility, as without the leash).
    """
    sc, leash = leashed(20.0)
    m = plan(sc).metrics
    expected = leash.stiffness * m["distance_m"] / (2000.0 + leash.stiffness)
    assert m["final_error_m"] == pytest.approx(expected, rel=2e-3)  # measured: 1.4e-4
    assert m["limiting"] == "leash:hand"
    sc, leash = leashed(2.0)
    m = plan(sc).metrics
    assert m["reached"]
    assert m["limiting"] == plan(build_scenario(load_config(FIG3))).metrics["limiting"]


def test_a_user_field_refuses_a_start():
    """``check_start`` is asked before the plan relaxes its start."""
    sc, _ = leashed(1000.0, refuse_start=True)
    with pytest.raises(TaskError, match="the leash refuses this start"):
        plan(sc)


def test_default_hooks_are_neutral():
    """A field that implements nothing but the flow adds nothing to a plan's records."""

    class Quiet(Leash):
        recorded_frames = Field.recorded_frames
        sample_series = Field.sample_series
        plan_metrics = Field.plan_metrics
        limit_label = Field.limit_label

    sc = build_scenario(load_config(FIG3))
    quiet = Quiet(sc.robot, 1000.0)
    assert quiet.recorded_frames() == ()
    assert quiet.metrics_frame is None
    assert quiet.contact_frames() == []
    assert (
        quiet.effector_path(
            Samples(np.zeros(1), np.zeros((1, 7)), np.zeros((1, 3)), np.zeros((1, 0, 3)))
        )
        is None
    )
    pull, tau = np.array([1.0, 2.0]), np.array([-3.0, 0.5])
    assert quiet.opposition(None, 0.0, pull, tau) == {"leash": 2.0}  # -(1 * -3 + 2 * 0.5)


def test_the_range_walls_split_their_opposition_by_joint():
    """``rom:<joint>`` takes ``-pull_i tau_i`` of its own joint only."""
    sc = build_scenario(load_config(FIG3))
    rom = next(f for f in sc.composer.fields if f.name == "rom")
    nv = sc.robot.nv
    pull, tau = np.arange(1.0, nv + 1), np.linspace(-1.0, 1.0, nv)
    parts = rom.opposition(sc.composer.state, 0.0, pull, tau)
    assert list(parts) == [f"rom:{n}" for n in rom.ranges.names]
    for name, iv in zip(rom.ranges.names, rom.ranges.idx_v, strict=True):
        assert parts[f"rom:{name}"] == -pull[iv] * tau[iv]
    assert sum(parts.values()) == pytest.approx(-float(pull @ tau))


def test_field_base_and_the_program_do_not_import_each_other():
    """The Term types live in the dependency-free :mod:`pmp_pin.terms`: no import circle.

    In a fresh interpreter the compiled program loads no field module, and ``fields/base.py``
    imports of pmp_pin only the errors and the terms.
    """
    code = (
        "import sys, pmp_pin.program\n"
        "loaded = [m for m in sys.modules if m.startswith('pmp_pin.fields')]\n"
        "assert not loaded, loaded\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, timeout=120)

    tree = ast.parse((ROOT / "pmp_pin" / "fields" / "base.py").read_text())
    runtime = [
        node.module
        for node in tree.body  # module level: the TYPE_CHECKING block is an If, not an import
        if isinstance(node, ast.ImportFrom) and node.level
    ]
    assert sorted(runtime) == ["errors", "terms"]
    terms = ast.parse((ROOT / "pmp_pin" / "terms.py").read_text())
    assert not [n for n in terms.body if isinstance(n, ast.ImportFrom) and n.level]


def test_a_program_goes_stale_when_a_field_changes_its_terms(planar, humanoid):
    """A packed program is stale exactly when a field's :attr:`Field.generation` moved.

    A restarted focal field has a new moving target (a new generation at every start); the foot
    anchors are taken at the first start only (one new generation, then none).
    """
    from pmp_pin.program import Program
    from pmp_pin.state import RobotState

    state = RobotState(planar)
    focal = pp.FocalField(planar, 1.0, offset=[0.1, 0.0])
    focal.start(state, 0.0)
    program = Program(state, [focal])
    assert not program.stale()
    before = focal.generation
    focal.start(state, 0.5)
    assert focal.generation == before + 1
    assert program.stale()
    assert not Program(state, [focal]).stale()

    state = RobotState(humanoid)
    feet = pp.FootAnchorField(humanoid, ["rleg_effector_body", "lleg_effector_body"])
    assert feet.generation == 0
    feet.start(state, 0.0)
    program = Program(state, [feet])
    feet.start(state, 1.0)  # the anchors stay: the program stays current
    assert feet.generation == 1
    assert not program.stale()
