"""Support regions (pmp_pin/support.py): signed distances against hand-computed values.

Inside, the signed distance is the smallest distance to an edge's line; outside it is minus the
Euclidean distance to the polygon, which is the distance to an edge in an edge's region and to a
corner in a corner's region (there the most violated half-plane underestimates it).
"""

import math

import numpy as np
import pytest

from pmp_pin.support import Support

# the unit square (given out of order, with an interior point the hull drops) and a 3-4-5 triangle
SQUARE = Support.polygon(np.array([[1, 1], [0, 0], [0.5, 0.5], [1, 0], [0, 1]], dtype=float))
TRIANGLE = Support.polygon(np.array([[0, 0], [4, 0], [0, 3]], dtype=float))

SQUARE_CASES = [
    ((0.2, 0.5), 0.2),  # inside, nearest the x = 0 edge
    ((0.5, 0.5), 0.5),  # the centre
    ((1.0, 0.5), 0.0),  # on an edge
    ((1.0, 1.0), 0.0),  # on a corner
    ((0.5, -0.3), -0.3),  # outside, in the region of the edge y = 0
    ((2.0, 3.0), -math.sqrt(5.0)),  # corner (1, 1)'s region; the worst half-plane says -2
    ((-0.3, -0.4), -0.5),  # corner (0, 0)'s region
]
TRIANGLE_CASES = [
    ((1.0, 1.0), 1.0),  # inside: 1 from both legs and (12 - 3 - 4) / 5 = 1 from 3x + 4y = 12
    ((4.0, 3.0), -2.4),  # beyond the hypotenuse: (12 + 12 - 12) / 5, foot (2.56, 1.08) on it
    ((5.0, -1.0), -math.sqrt(2.0)),  # corner (4, 0)'s region, inside the hypotenuse's half-plane
    ((-1.0, 1.5), -1.0),  # the region of the leg x = 0
    ((-3.0, 7.0), -5.0),  # corner (0, 3)'s region: |(-3, 4)|
]


@pytest.mark.parametrize(("support", "cases"), [(SQUARE, SQUARE_CASES), (TRIANGLE, TRIANGLE_CASES)])
def test_polygon_signed_distance_against_hand_values(support, cases):
    points = np.array([p for p, _ in cases])
    expected = np.array([d for _, d in cases])
    for p, d in cases:  # one point at a time gives a scalar
        got = support.signed_distance(np.array(p))
        assert np.ndim(got) == 0 and float(got) == pytest.approx(d, abs=1e-15)
    np.testing.assert_allclose(support.signed_distance(points), expected, rtol=1e-15, atol=1e-15)
    # inside (> 0) exactly where every half-plane holds
    inside = (support.edge_distances(points) > 0).all(axis=1)
    np.testing.assert_array_equal(support.signed_distance(points) > 0, inside)


def test_polygon_geometry():
    assert len(SQUARE.vertices) == 4  # the interior point is not a corner
    np.testing.assert_allclose(np.linalg.norm(TRIANGLE.normals, axis=1), 1.0, rtol=1e-15)
    # outward normals: the centre is inside every half-plane
    assert np.all(TRIANGLE.edge_distances(TRIANGLE.center) > 0)
    assert SQUARE.width == pytest.approx(1.0, rel=1e-15, abs=0)
    assert TRIANGLE.width == pytest.approx(2.4, rel=1e-15, abs=0)  # the smallest altitude, 12 / 5


def test_interval_signed_distance():
    # [-0.05, 0.25] along y: min(y + 0.05, 0.25 - y) on both sides of the interval
    support = Support.interval(1, -0.05, 0.25)
    ys = np.array([0.1, 0.25, 0.3, -0.2, -0.05, 0.0])
    expected = np.array([0.15, 0.0, -0.05, -0.15, 0.0, 0.05])
    np.testing.assert_allclose(support.signed_distance(ys[:, None]), expected, rtol=0, atol=1e-15)
    assert float(support.signed_distance(np.array([0.3]))) == pytest.approx(-0.05, abs=1e-15)
    assert support.width == pytest.approx(0.3, rel=1e-15, abs=0)
    np.testing.assert_array_equal(support.ground(np.array([[1.0, 2.0, 3.0]])), [[2.0]])


def test_polygon_in_other_ground_axes():
    # a support in the x-z plane reads world x and z
    support = Support.polygon(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float), axes=(0, 2))
    p_world = np.array([[0.5, 9.0, -0.3], [2.0, -9.0, 3.0]])
    np.testing.assert_allclose(
        support.signed_distance(support.ground(p_world)), [-0.3, -math.sqrt(5)], rtol=1e-15
    )
