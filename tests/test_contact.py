"""The two-foot contact split (pmp_pin/contact.py, WrenchDistributor) in closed forms and at limits.

Two flat 20 x 10 cm soles (``r^2`` = mean squared corner distance = 0.1^2 + 0.05^2 = 0.0125 m^2),
world-aligned, an 80 kg weight. Complements tests/test_feasibility.py (symmetric stance, the QP
moving the load, infeasible wrenches, yaw).
"""

import numpy as np
import pytest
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
