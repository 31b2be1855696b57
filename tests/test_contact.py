"""The two-foot contact split (pmp_pin/contact.py, WrenchDistributor) in closed forms and at limits.

Two flat 20 x 10 cm soles (``r^2`` = mean squared corner distance = 0.1^2 + 0.05^2 = 0.0125 m^2),
world-aligned, an 80 kg weight. Complements tests/test_feasibility.py (symmetric stance, the QP
moving the load, infeasible wrenches, yaw).
"""

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_feasibility import MU, balance, split, two_feet, weight_at

from pmp_pin.contact import FRICTION_FACES, WrenchDistributor

R2 = 0.1**2 + 0.05**2  # [m^2] the soles' torque scale r^2
WEIGHT = 80 * 9.81  # [N]


def test_asymmetric_stance_shares_the_load_by_the_least_squares_rule():
    # Feet at y = +0.1 and -0.2 (centre -0.05), the CoP at (x_c, 0) = (0.03, 0): y_c = 0.05 from
    # the centre, half-distance d = 0.15. Minimising sum f_i^2 + |tau_i|^2 / r^2 under the balance:
    #   f_left = F / 2 (1 + y_c d / (d^2 + r^2)) = 0.6071 F  (a lever without ankle torques: 2/3),
    #   tau_x = y_c F r^2 / (2 (d^2 + r^2)) at each foot, tau_y = -x_c F / 2 at each foot
    # (both feet's CoPs at x = x_c), no horizontal force, no yaw.
    surfaces, rot, _ = two_feet()
    pos = np.array([[[0.0, 0.1, 0.0], [0.0, -0.2, 0.0]]])
    x_c, y_c, d = 0.03, 0.05, 0.15
    wrench = weight_at(np.array([x_c, 0.0, 0.9]))
    sol = split(surfaces, rot, pos, wrench)
    assert sol.feasible.all()
    left, right = sol.wrench_contact[0] / WEIGHT
    share = 0.5 * (1 + y_c * d / (d**2 + R2))
    tau_x = y_c * R2 / (2 * (d**2 + R2))
    np.testing.assert_allclose(left, [0, 0, share, tau_x, -x_c / 2, 0], rtol=0, atol=2e-15)
    np.testing.assert_allclose(right, [0, 0, 1 - share, tau_x, -x_c / 2, 0], rtol=0, atol=2e-15)
    np.testing.assert_allclose(balance(sol, pos), wrench[0], rtol=0, atol=1e-12 * WEIGHT)


@pytest.mark.parametrize(
    ("angle", "limit"),
    [
        (0.0, MU),  # along a pyramid edge: the full mu
        (np.pi / FRICTION_FACES, MU * np.cos(np.pi / FRICTION_FACES)),  # mid-face: mu cos(pi / 8)
    ],
)
def test_friction_limited_push_is_split_up_to_the_pyramid_and_no_further(angle, limit):
    # A horizontal push at the ground (no moment from it) with the CoP at y = 0.05: the left foot
    # carries about 61 %, the right 39 %, so the feet must share the push by their loads (the
    # same horizontal force on both would be too much for the lighter foot). Feasible at 0.99 x
    # the inscribed pyramid's bound, infeasible at 1.01 x.
    surfaces, rot, pos = two_feet()
    direction = np.array([np.cos(angle), np.sin(angle)])
    for factor, feasible in ((0.99, True), (1.01, False)):
        push = factor * limit * WEIGHT * direction
        wrench = weight_at(np.array([0.0, 0.05, 0.0]), horizontal=tuple(push))
        sol = split(surfaces, rot, pos, wrench)
        assert sol.feasible.all() == feasible, factor
        np.testing.assert_allclose(balance(sol, pos), wrench[0], rtol=0, atol=1e-12 * WEIGHT)
        if feasible:
            w = sol.wrench_contact[0]
            for i, s in enumerate(surfaces):
                assert s.contains(w[i], tolerance=1e-9)
                assert np.hypot(w[i, 0], w[i, 1]) <= MU * w[i, 2] * (1 + 1e-9)


@pytest.mark.parametrize(("axis", "edge"), [(1, 0.15), (0, 0.10)])
def test_centre_of_pressure_at_a_sole_edge(axis, edge):
    # The total CoP just inside the left sole's outer edge (y = 0.15) or the toes (x = 0.1):
    # feasible up to the edge, infeasible beyond it.
    # At the toes both feet carry half the weight with their CoPs at the total's x.
    # At the outer edge the left sole pushes at its edge (local y = 0.05) and the right sole
    # takes the rest, also at its edge (world y = -0.05): the moments give f_r = -offset / 0.2.
    surfaces, rot, pos = two_feet()
    for offset, feasible in ((-1e-4, True), (-1e-6, True), (1e-6, False), (1e-4, False)):
        point = np.array([0.0, 0.0, 0.9])
        point[axis] = edge + offset
        wrench = weight_at(point)
        sol = split(surfaces, rot, pos, wrench)
        assert sol.feasible.all() == feasible, offset
        np.testing.assert_allclose(balance(sol, pos), wrench[0], rtol=0, atol=1e-11 * WEIGHT)
        if not feasible:
            continue
        w = sol.wrench_contact[0]
        # each foot's CoP in its sole frame: x = -tau_y / f_z, y = tau_x / f_z
        cop = np.where(axis == 0, -w[:, 4], w[:, 3]) / w[:, 2]
        if axis == 0:
            np.testing.assert_allclose(w[:, 2], WEIGHT / 2, rtol=1e-12)
            np.testing.assert_allclose(cop, edge + offset, rtol=0, atol=1e-12)
        else:
            np.testing.assert_allclose(cop, 0.05, rtol=0, atol=1e-9)
            assert w[1, 2] == pytest.approx(-offset / 0.2 * WEIGHT, rel=1e-6, abs=0)


def test_the_quick_necessary_test_never_rejects_a_feasible_wrench():
    # may_balance screens samples before the QP: the total force within friction of the ground
    # normal, the CoP in the hull of all the corners (x in [-0.1, 0.1], y in [-0.15, 0.15]),
    # widened by 2 mm. It must pass every feasible wrench and reject the clear cases.
    surfaces, rot, pos = two_feet()
    distributor = WrenchDistributor(surfaces)
    geometry = distributor.geometry(rot, pos)
    cases = [
        (weight_at(np.array([0.0, 0.0, 0.9])), True),
        (weight_at(np.array([0.0, 0.0, 0.0]), horizontal=(0.999 * MU * WEIGHT, 0.0)), True),
        (weight_at(np.array([0.0, 0.0, 0.0]), horizontal=(1.001 * MU * WEIGHT, 0.0)), False),
        (weight_at(np.array([0.0, 0.1515, 0.9])), True),  # outside, but within the 2 mm slack
        (weight_at(np.array([0.0, 0.153, 0.9])), False),
        (weight_at(np.array([-0.103, 0.0, 0.9])), False),
        (-weight_at(np.array([0.0, 0.0, 0.9])), False),  # pulling on the ground
    ]
    wrenches = np.vstack([w for w, _ in cases])
    expected = np.array([ok for _, ok in cases])
    np.testing.assert_array_equal(distributor.may_balance(wrenches, geometry), expected)


def _exact_qp(distributor, mapping, rhs, must_solve=True):
    """The split's QP for one sample with its own balance matrix, solved by DAQP from scratch:
    the optimum and its active faces (None when infeasible and not ``must_solve``)."""
    import daqp

    m = len(distributor.cones)
    a = np.vstack([distributor.cones, mapping])
    upper = np.concatenate([np.zeros(m), rhs])
    lower = np.concatenate([np.full(m, -1e30), rhs])
    sense = np.concatenate([np.zeros(m, dtype=np.int32), np.full(6, 5, dtype=np.int32)])
    x, _, flag, info = daqp.solve(
        np.diag(distributor.weights), np.zeros(distributor.n_vars), a, upper, lower, sense
    )
    if not must_solve and flag == -1:  # DAQP_EXIT_INFEASIBLE
        return None
    assert flag == 1, flag
    return np.asarray(x), np.flatnonzero(np.asarray(info["lam"])[:m])


def _drifting_motion(count=60, seed=3):
    """Feet drifting by up to ~10 um and 1e-4 rad while the CoP sweeps to the left sole's edge and
    a growing forward push loads the friction pyramids: the closed form leaves the cones."""
    rng = np.random.default_rng(seed)
    surfaces, rot, pos = two_feet()
    rot = np.repeat(rot, count, axis=0)
    pos = np.repeat(pos, count, axis=0) + rng.normal(scale=5e-6, size=(count, 2, 3))
    for k in range(count):
        for i in range(2):
            rot[k, i] = pin.exp3(rng.normal(scale=5e-5, size=3))
    s = np.linspace(0.0, 1.0, count)
    wrenches = np.vstack(
        [
            weight_at(np.array([0.04 * t, 0.12 * t, 0.1]), horizontal=(0.4 * MU * WEIGHT * t, 0))
            for t in s
        ]
    )
    return surfaces, rot, pos, wrenches


def test_a_motions_split_is_each_samples_exact_optimum_with_few_qp_solves(monkeypatch):
    # Along a motion the distributor certifies the last active set by the KKT conditions and calls
    # DAQP only where the active set changes; every sample must still be the exact optimum of its
    # own QP (its own drifted feet), as a fresh DAQP solve gives it.
    surfaces, rot, pos, wrenches = _drifting_motion()
    distributor = WrenchDistributor(surfaces)
    geometry = distributor.geometry(rot, pos)
    calls = []
    solve = distributor._solve
    monkeypatch.setattr(distributor, "_solve", lambda *a: calls.append(1) or solve(*a))
    sol = distributor.distribute(wrenches, geometry)
    rhs = wrenches.copy()
    rhs[:, 3:] -= np.cross(geometry.center, wrenches[:, :3])
    leaving = 0
    for k in range(len(wrenches)):
        exact, active = _exact_qp(distributor, geometry.mapping[k], rhs[k])
        leaving += len(active) > 0
        got = sol.wrench_contact[k].ravel()
        np.testing.assert_allclose(got, exact, rtol=0, atol=1e-9 * np.abs(exact).max())
    assert sol.feasible.all()
    assert leaving >= 20, leaving  # the case tests the QP path, not only the closed form
    assert len(calls) <= leaving // 3, (len(calls), leaving)
    c = distributor.counts
    assert c["qp"] == len(calls) and c["closed_form"] == len(wrenches) - leaving, c
    assert c["samples"] == c["closed_form"] + c["screened_out"] + c["active_set"] + c["qp"], c


def test_the_kkt_certificate_accepts_only_the_optimum():
    # The distributor's _sweep (kernels.contact.active_set_sweep) accepts a guessed active set only
    # when the KKT conditions hold, which for a strictly convex QP certifies the unique optimum. Guesses: every sample's true active set
    # tried on every other sample (along a motion the guess is a neighbour's set: a set with a
    # face too many is primal feasible and only the multipliers' signs reject it), one face
    # removed from the true set, and random sets. Each accepted guess must give the optimum.
    surfaces, rot, pos, wrenches = _drifting_motion()
    distributor = WrenchDistributor(surfaces)
    geometry = distributor.geometry(rot, pos)
    rhs = wrenches.copy()
    rhs[:, 3:] -= np.cross(geometry.center, wrenches[:, :3])
    exact = [_exact_qp(distributor, geometry.mapping[k], rhs[k]) for k in range(len(rhs))]

    def certify(k, active):
        out = np.full((1, distributor.n_vars), np.nan)
        active = np.asarray(active, dtype=np.int64)
        done = distributor._sweep(
            geometry.mapping[k : k + 1], rhs[k][None], np.zeros(1, np.int64), 0, active, out
        )
        return out[0] if done == 1 else None

    rng = np.random.default_rng(0)
    m = len(distributor.cones)
    accepted = rejected_supersets = 0
    for k in range(0, len(rhs), 3):
        optimum, true_set = exact[k]
        guesses = [a for _, a in exact] + [np.delete(true_set, i) for i in range(len(true_set))]
        guesses += [rng.choice(m, size=rng.integers(1, 6), replace=False) for _ in range(10)]
        for active in guesses:
            got = certify(k, active)
            if got is None:
                rejected_supersets += set(true_set) < set(active)
                continue
            accepted += 1
            scale = np.abs(optimum).max()
            np.testing.assert_allclose(got, optimum, rtol=0, atol=1e-9 * scale, err_msg=str(k))
        assert certify(k, true_set) is not None, k
    assert accepted >= 20 and rejected_supersets >= 10, (accepted, rejected_supersets)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    seed=st.integers(0, 2**31 - 1),
    half_width=st.floats(0.08, 0.25),
    yaw=st.floats(-0.5, 0.5),
    cop_end=st.tuples(st.floats(-0.14, 0.14), st.floats(-0.4, 0.4)),
    push_end=st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8)),
)
def test_the_split_is_a_fresh_qps_optimum_on_random_motions(
    seed, half_width, yaw, cop_end, push_end
):
    # Random stances (feet apart by 2 x half_width, toed in or out by +-yaw, drifting by ~10 um)
    # and random ground-wrench paths, from standing still to a CoP and a horizontal push (x mu W)
    # that may leave the support: each sample is feasible exactly when a fresh DAQP solve of its
    # own QP is, and then its split is that solve's optimum.
    rng = np.random.default_rng(seed)
    surfaces, _, _ = two_feet()
    count = 25
    rot = np.empty((count, 2, 3, 3))
    pos = np.empty((count, 2, 3))
    for k in range(count):
        for i, (side, turn) in enumerate(((1, yaw), (-1, -yaw))):
            rot[k, i] = pin.exp3(np.array([0, 0, turn]) + rng.normal(scale=5e-5, size=3))
            pos[k, i] = np.array([0.0, side * half_width, 0.0]) + rng.normal(scale=5e-6, size=3)
    s = np.linspace(0.0, 1.0, count) ** 2
    wrenches = np.vstack(
        [
            weight_at(
                np.array([cop_end[0] * t, cop_end[1] * t, 0.1]),
                horizontal=(push_end[0] * MU * WEIGHT * t, push_end[1] * MU * WEIGHT * t),
            )
            for t in s
        ]
    )
    distributor = WrenchDistributor(surfaces)
    geometry = distributor.geometry(rot, pos)
    sol = distributor.distribute(wrenches, geometry)
    rhs = wrenches.copy()
    rhs[:, 3:] -= np.cross(geometry.center, wrenches[:, :3])
    for k in range(count):
        exact = _exact_qp(distributor, geometry.mapping[k], rhs[k], must_solve=False)
        assert sol.feasible[k] == (exact is not None), k
        if exact is not None:
            scale = np.abs(exact[0]).max()
            got = sol.wrench_contact[k].ravel()
            np.testing.assert_allclose(got, exact[0], rtol=0, atol=1e-9 * scale, err_msg=str(k))
