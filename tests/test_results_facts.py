"""The verdicts of docs/results.md on hand-made facts: each flips where its threshold says."""

import math
import sys

import numpy as np
import pytest
from conftest import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import results_facts as rf  # tools/results_facts.py


def plan(q_peak=100.0, **kw) -> rf.PlanFacts:
    values = {
        "q_peak": q_peak,
        "peak_joint": "ankle",
        "peak_time": 0.5,
        "static_peak": 40.0,
        "dynamic_peak": 60.0,
        "static_final": 40.0,
        "com_range_mm": None,
        "com_margin_mm": 50.0,
        "final_error_mm": 0.5,
        "path_dev_mm": 1.0,
        "reached": True,
        "peak_speed": 0.8,
        "peak_speed_expected": 0.8,
        "q0": np.zeros(3),
        "q": np.zeros((5, 3)),
        "joint_names": ("ankle", "hip", "shoulder"),
    }
    values.update(kw)
    return rf.PlanFacts(**values)


def run(default=None, adapted=None, **kw) -> rf.RunFacts:
    return rf.RunFacts(name="r", spec=None, default=default or plan(), adapted=adapted, **kw)


def test_a_reduction_is_significant_from_the_threshold_on():
    at = run(adapted=plan(100.0 * (1 - rf.SIGNIFICANT)))
    below = run(adapted=plan(100.0 * (1 - rf.SIGNIFICANT) + 0.01))
    assert rf.significant_reductions({"a": at, "b": at})[0] is True
    ok, reductions, small = rf.significant_reductions({"a": at, "b": below})
    assert ok is False and small == ["b"] and reductions["a"] == pytest.approx(rf.SIGNIFICANT)
    assert rf.significant_reductions({"a": run()}) == (True, {}, [])  # nothing adapted: no claim
    assert rf.halves_q_peak(run(adapted=plan(50.0))) and not rf.halves_q_peak(
        run(adapted=plan(50.1))
    )


def test_the_hand_path_and_speed_are_the_same_up_to_their_thresholds():
    def verdict(dev_mm, speed):
        return rf.same_path_and_speed(
            {"a": run(adapted=plan(path_dev_mm=dev_mm, peak_speed=speed))}
        )

    ok, worst_dev, worst_speed = verdict(rf.SAME_PATH_MM, 0.8)
    assert ok and worst_dev == rf.SAME_PATH_MM and worst_speed == 0.0
    assert not verdict(rf.SAME_PATH_MM + 0.01, 0.8)[0]
    assert verdict(1.0, 0.8 * (1 + 0.99 * rf.SAME_SPEED_SHARE))[0]
    assert not verdict(1.0, 0.8 * (1 + 1.01 * rf.SAME_SPEED_SHARE))[0]


def test_some_direction_deviates_more_from_twice_the_smallest_deviation():
    assert rf.direction_contrast({"a": 1.0, "b": 2.0, "c": 1.5}) == (True, "b", "a", 2.0)
    ok, _, _, ratio = rf.direction_contrast({"a": 1.0, "b": 1.99})
    assert not ok and ratio == pytest.approx(1.99)


def test_the_prominent_dof_shifts_down_only_from_the_upper_body_and_monotonically():
    assert rf.shifts_down(["upper", "trunk", "lower"]) is True
    assert rf.shifts_down(["upper", "upper", "lower"]) is True
    assert rf.shifts_down(["upper", "lower", "trunk"]) is False  # back up
    assert rf.shifts_down(["trunk", "lower"]) is False  # never on the upper body
    assert rf.shifts_down(["upper", "upper"]) is False  # never leaves it
    assert rf.shifts_down(["upper"]) is None and rf.shifts_down(["upper", "?"]) is None


def test_the_wall_regime_starts_where_the_com_field_cancels_half_the_pull():
    def regime(com):
        fields = {"t": 0.4, "joint": "ankle", "com": com, "focal": 1.0}
        return rf.regime(run(default=plan(130.0), peak_fields=fields))[0]

    assert regime(-rf.WALL_SHARE) == "wall"
    assert regime(-rf.WALL_SHARE + 0.01) == "paper"
    assert rf.regime(run(default=plan(rf.PAPER_RANGE_NM[1] + 1)))[0].endswith(
        "above the paper's range"
    )


def test_both_plans_start_from_the_same_posture_within_one_degree():
    def moved(deg):
        q0 = np.array([0.0, math.radians(deg), 0.0])
        return rf.same_start({"a": run(adapted=plan(q0=q0))})

    ok, worst, by_run = moved(0.99 * rf.SAME_START_DEG)
    assert ok and worst == "a" and by_run["a"] == pytest.approx(0.99 * rf.SAME_START_DEG)
    assert moved(1.01 * rf.SAME_START_DEG)[0] is False
    assert rf.same_start({"a": run()}) == (None, None, {})


def test_two_adaptations_are_similar_within_half_a_decade_and_15_percent():
    def pair(cvec_b, q_b):
        a = run(adapted=plan(80.0), cvec=[1.0, 0.1])
        b = run(adapted=plan(q_b), cvec=cvec_b)
        return rf.similar_adaptations(a, b)

    assert pair([1.0, 0.1 * 10**rf.SIMILAR_DECADES * 0.99], 80.0)[0]
    assert not pair([1.0, 0.1 * 10**rf.SIMILAR_DECADES * 1.01], 80.0)[0]
    assert pair([1.0, 0.1], 80.0 / (1 + 0.99 * rf.SIMILAR_TORQUE))[0]
    assert not pair([1.0, 0.1], 80.0 / (1 + 1.01 * rf.SIMILAR_TORQUE))[0]


def test_upper_limb_dofs_above_lower_limb_ones():
    groups = ["ankle", "hip", "shoulder", "elbow"]
    above = run(adapted=plan(), groups=groups, cvec=[0.1, 0.2, 0.3, 1.0])
    below = run(adapted=plan(), groups=groups, cvec=[0.1, 0.4, 0.3, 1.0])
    assert rf.upper_above_lower({"a": above})[0] is True
    ok, verdicts = rf.upper_above_lower({"a": above, "b": below})
    assert ok is False and verdicts["b"][0] is False
    assert rf.shoulder_prominent({"a": above}) == (False, {"a": "elbow"})
    assert rf.shoulder_prominent({"a": run()}) == (None, {})


def test_the_stored_facts_are_checked_with_the_pages_tolerance():
    from test_results_page import results_tool

    tool = results_tool()
    stored = {"figures": {"fig3": {"fig3": {"q_peak_adapted_nm": 62.3, "reached": True}}}}
    same = {"figures": {"fig3": {"fig3": {"q_peak_adapted_nm": 62.4, "reached": True}}}}
    moved = {"figures": {"fig3": {"fig3": {"q_peak_adapted_nm": 64.3, "reached": True}}}}
    flipped = {"figures": {"fig3": {"fig3": {"q_peak_adapted_nm": 62.3, "reached": False}}}}
    assert tool.compare_facts(stored, same) == []
    assert tool.compare_facts(stored, moved) and tool.compare_facts(stored, flipped)
    assert tool.compare_facts(stored, {"figures": {}})  # a run gone
