"""The compliance adaptation's objectives and dynamic constraints (pmp_pin.adaptation).

The descent is first run on quadratic toys whose constrained optimum is known in closed form,
then end to end on the planar body and Talos.
"""

import math

import numpy as np
import pytest
from conftest import ROOT

import pmp_pin as pp
from pmp_pin.adaptation import (
    PENALTY_GUARD,
    Adapter,
    Outcome,
    constraint_excess,
    constraint_penalty,
)
from pmp_pin.config import load_config
from pmp_pin.feasibility import Dynamics
from pmp_pin.runner import run

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
TALOS_ADAPT = ROOT / "configs" / "humanoids" / "talos_adapt.yaml"
SAMPLES = np.linspace(0.5, 1.0, 21)
"""A plan's shape over time: the toys' series peak at the last sample."""


def toy(q_peak, effort):
    """An evaluator of log-compliances x = log c: Q_peak(x) [N m] and effort ratio(x)."""

    def evaluate(c):
        x = np.log(c)
        e = effort(x)
        return Outcome(
            q_peak=q_peak(x),
            surrogate=q_peak(x),
            final_error=0.0,
            com_margin=math.inf,
            rom_margin=math.inf,
            effort=e,
            effort_surrogate=e,
            penalties={"effort": constraint_penalty((e * SAMPLES - 1.0) / 0.1)},
        )

    return evaluate


def descend(evaluate, steps=40, **kwargs):
    return Adapter(
        evaluate, np.ones(2), [np.array([0]), np.array([1])], steps=steps, **kwargs
    ).run()


def test_penalty_is_zero_inside_the_guard_and_quadratic_beyond():
    assert constraint_penalty(np.array([-3.0, -1.0, -PENALTY_GUARD])) == 0.0
    np.testing.assert_allclose(constraint_penalty(np.array([-0.2, 0.0, 0.5])), 0.1**2 + 0.6**2)
    assert constraint_penalty(np.array([np.nan])) == pytest.approx((10 + PENALTY_GUARD) ** 2)
    assert constraint_penalty(np.zeros(0)) == 0.0
    # C1 at the guard: the one-sided slopes agree (the finite differences of the descent exist)
    h = 1e-6
    for e0 in (-PENALTY_GUARD, 0.3):
        left = (constraint_penalty(np.array([e0])) - constraint_penalty(np.array([e0 - h]))) / h
        right = (constraint_penalty(np.array([e0 + h])) - constraint_penalty(np.array([e0]))) / h
        assert abs(left - right) < 1e-5
        np.testing.assert_allclose(right, 2 * (e0 + PENALTY_GUARD), atol=1e-5)


def test_excess_series_are_in_the_documented_units():
    t = np.arange(3) * 0.1
    dyn = Dynamics(
        t=t,
        friction=0.7,
        zmp_margin=np.array([0.02, -0.005, 0.0]),
        normal_force=np.full(3, 800.0),
        friction_ratio=np.array([0.1, 0.77, 0.7]),
        effort_ratio=np.array([[0.5, 1.05], [1.0, 0.2], [0.9, 0.9]]),
    )
    e = constraint_excess(dyn, 0.7)
    np.testing.assert_allclose(e["zmp"], [-2.0, 0.5, 0.0])  # cm below a zero margin
    np.testing.assert_allclose(e["friction"], [-6.0 / 0.7, 1.0, 0.0])  # tenths of mu
    np.testing.assert_allclose(e["effort"], [[-5.0, 0.5], [0.0, -8.0], [-1.0, -1.0]])  # tenths
    bare = constraint_excess(Dynamics(t=t, friction=0.7), 0.7)
    assert all(len(v) == 0 for v in bare.values())


def test_a_binding_effort_constraint_stops_the_descent_on_its_boundary():
    # Q_peak = 10 + |x - 1|^2 is lowest at x = (1, 1), where the effort ratio 0.6 + 0.5 x0 is 1.1.
    # With the constraint the optimum is x = (0.8, 1) (ratio 1, Q_peak 10.04), and the penalties
    # aim 1 % inside. Steps normalised by the largest slope slide slowly along an active
    # constraint (its penalty's slope dominates), so x1 gets only part of the way in 40 steps.
    evaluate = toy(lambda x: 10 + (x[0] - 1) ** 2 + (x[1] - 1) ** 2, lambda x: 0.6 + 0.5 * x[0])
    free = descend(evaluate)
    assert free.adapted.log_cvec[0] == pytest.approx(1.0, abs=0.03)
    assert free.adapted.effort > 1.05  # the unconstrained optimum overloads
    held = descend(evaluate, constraints=("effort",))
    x0, x1 = held.adapted.log_cvec
    assert held.adapted.feasible and held.adapted.effort <= 1.0
    assert 0.75 < x0 <= 0.8 and 0.75 < x1 < 1.0
    assert 10.04 < held.adapted.q_peak < 10.1 < held.initial.q_peak
    assert all(h.feasible == (h.effort <= 1.0) for h in held.history)


def test_a_feasible_step_beats_an_infeasible_start_even_at_a_higher_peak():
    # Cvec = 1 (x = 0) has the lowest Q_peak but overloads (ratio 1.2); the lowest feasible peak
    # is at x0 = 0.4 (ratio 1). The old rule kept the infeasible start as "best".
    evaluate = toy(lambda x: 10 + x[0] ** 2 + x[1] ** 2, lambda x: 1.2 - 0.5 * x[0])
    result = descend(evaluate, steps=25, constraints=("effort",))
    assert not result.initial.feasible
    assert result.adapted.feasible and result.adapted.q_peak > result.initial.q_peak
    assert 0.4 <= result.adapted.log_cvec[0] < 0.45


def test_the_effort_objective_lowers_the_effort_not_the_peak():
    # Q_peak is lowest at x0 = 1, the effort ratio 0.6 + 0.1 (x0 + 1)^2 at x0 = -1.
    evaluate = toy(
        lambda x: 10 + (x[0] - 1) ** 2 + x[1] ** 2, lambda x: 0.6 + 0.1 * (x[0] + 1) ** 2
    )
    peak = descend(evaluate)
    effort = descend(evaluate, objective_name="effort")
    assert peak.adapted.log_cvec[0] == pytest.approx(1.0, abs=0.03)
    assert effort.adapted.log_cvec[0] == pytest.approx(-1.0, abs=0.03)
    assert effort.adapted.effort == pytest.approx(0.6, abs=1e-3)
    assert effort.objective == "effort" and peak.objective == "q_peak"


def test_the_adapter_refuses_unknown_objectives_and_constraints():
    evaluate = toy(lambda x: 1.0, lambda x: 0.5)
    with pytest.raises(ValueError, match="objective"):
        Adapter(evaluate, np.ones(2), [np.array([0])], objective_name="speed")
    with pytest.raises(ValueError, match="zmp, friction, effort"):
        Adapter(evaluate, np.ones(2), [np.array([0])], constraints=("slip",))


def test_config_keys_objective_and_constraints():
    spec = load_config(FIG3).spec.adaptation
    assert spec.objective == "q_peak" and spec.constraints == []  # the paper's rule
    with pytest.raises(pp.ConfigError, match=r"adaptation.constraints"):
        load_config(FIG3, ["adaptation.constraints=[zmp, zmp]"])
    with pytest.raises(pp.ConfigError, match=r"adaptation.constraints"):
        load_config(FIG3, ["adaptation.constraints=[slip]"])
    with pytest.raises(pp.ConfigError, match=r"adaptation.objective"):
        load_config(FIG3, ["adaptation.objective=speed"])
    with pytest.raises(pp.ConfigError, match=r"adaptation.constraints: zmp needs the ground"):
        run(load_config(FIG3, ["support=null", "adaptation.constraints=[zmp]"]), progress=False)


def test_planar_effort_objective_with_a_zmp_constraint():
    # Fig. 3's uniform plan tips the foot (ZMP 39 mm past the toe); the adaptation that lowers the
    # effort ratio under the ZMP constraint reports a plan inside the foot, and the effort keys.
    config = load_config(
        FIG3,
        ["adaptation.steps=6", "adaptation.objective=effort", "adaptation.constraints=[zmp]"],
    )
    m = run(config, progress=False).metrics
    assert m["initial_dynamics"]["zmp_min_margin_m"] < -0.03
    assert m["zmp_min_margin_m"] >= 0
    assert m["adaptation_objective"] == "effort" and m["adaptation_constraints"] == ["zmp"]
    assert m["effort_initial_ratio"] == m["initial"]["effort_max_ratio"]
    assert m["effort_adapted_ratio"] == m["effort_max_ratio"] < m["effort_initial_ratio"]
    assert m["effort_reduction"] == pytest.approx(
        1 - m["effort_adapted_ratio"] / m["effort_initial_ratio"]
    )
    assert m["q_peak_initial_nm"] > m["q_peak_adapted_nm"]  # the q_peak keys stay
    best = m["adaptation_history"][m["adaptation_best_step"]]
    assert best["feasible"] and best["zmp_margin"] >= 0
    # The penalised descent stalls 10 mm past the heel (a basin of the exterior penalty: measured);
    # the descent on the effort alone, the constraint judging its steps, meets it and is kept.
    assert any("the descent on the objective alone met them" in n for n in m["notes"])
    first = m["adaptation_history"][0]
    assert not first["feasible"] and first["objective"] < 1.1 * m["effort_initial_ratio"]


def test_talos_adaptation_under_every_constraint_ends_dynamically_feasible():
    # `down` from talos_reach with the arms as they were and no room for the CoP: the uniform plan
    # needs its ZMP 23 mm outside the soles and 1.006 of the left shoulder roll's limit.
    overrides = [
        "task.offset=[0.05, 0.0, -0.30]",
        "robot.posture={arm_left_2_joint: 25, arm_right_2_joint: -25}",
        "support.margin=0",
        "adaptation.steps=5",
    ]
    m = run(load_config(TALOS_ADAPT, overrides), progress=False).metrics
    initial = m["initial_dynamics"]
    assert not initial["dynamically_feasible"]
    assert initial["zmp_min_margin_m"] < -0.01 and initial["effort_max_ratio"] > 1.0
    assert m["adaptation_constraints"] == ["zmp", "friction", "effort"]
    assert m["dynamically_feasible"] and m["reached"], m["dynamic_violations"]
    assert m["com_min_margin_m"] > 0 and m["rom_min_margin_rad"] > 0
    assert m["adaptation_history"][m["adaptation_best_step"]]["feasible"]


def test_without_penalties_the_constraints_only_judge_the_steps():
    # penalize=False: the descent lowers Q_peak alone (to x = (1, 1), ratio 1.1), and each step's
    # feasibility still says whether it meets the effort limit.
    evaluate = toy(lambda x: 10 + (x[0] - 1) ** 2 + (x[1] - 1) ** 2, lambda x: 0.6 + 0.5 * x[0])
    judged = descend(evaluate, constraints=("effort",), penalize=False)
    free = descend(evaluate)
    assert [h.q_peak for h in judged.history] == [h.q_peak for h in free.history]
    assert all(h.feasible == (h.effort <= 1.0) for h in judged.history)
    assert any(h.feasible for h in judged.history) and not judged.history[-1].feasible
    assert judged.adapted.feasible  # the best step is the lowest feasible one, not the last
