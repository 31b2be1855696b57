"""The CoM walls' inset (``support.margin``): exact polygon offsets, and ``auto`` for held robots."""

import numpy as np
import pytest
from conftest import ROOT

import pmp_pin as pp
from pmp_pin.config import load_config
from pmp_pin.scenario import AUTO_MARGIN_SHARE, build_scenario
from pmp_pin.state import RobotState

TALOS = ROOT / "configs" / "humanoids" / "talos_reach.yaml"


def rounded_rectangle(half_x, half_y, radius, n=6):
    """A rectangle whose corners are arcs sampled by ``n`` points (a sole read from spheres)."""
    points = []
    for cx, cy, a0 in (
        (half_x - radius, half_y - radius, 0.0),
        (-half_x + radius, half_y - radius, np.pi / 2),
        (-half_x + radius, -half_y + radius, np.pi),
        (half_x - radius, -half_y + radius, 3 * np.pi / 2),
    ):
        for a in np.linspace(a0, a0 + np.pi / 2, n):
            points.append([cx + radius * np.cos(a), cy + radius * np.sin(a)])
    return np.array(points)


def test_inset_of_a_rectangle_is_the_smaller_rectangle():
    square = pp.Support.polygon([[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])
    inner = square.inset(0.02)
    lo, hi = inner.vertices.min(axis=0), inner.vertices.max(axis=0)
    np.testing.assert_allclose(lo, [-0.08, -0.03], atol=1e-12)
    np.testing.assert_allclose(hi, [0.08, 0.03], atol=1e-12)
    assert len(inner.vertices) == 4
    np.testing.assert_allclose(inner.width, square.width - 0.04, atol=1e-12)


def test_inset_swallows_rounded_corners_and_keeps_the_margin_everywhere():
    # A sole read from contact spheres has many short edges at its corners. Moving each vertex
    # along its bisector (what support.margin did before) left the front and back edges of G1's
    # support almost where they were; the exact inset has every boundary point `margin` inside.
    sole = pp.Support.polygon(rounded_rectangle(0.09, 0.15, 0.008))
    for margin in (0.01, 0.03, 0.06):
        inner = sole.inset(margin)
        np.testing.assert_allclose(sole.signed_distance(inner.vertices), margin, atol=1e-12)
        edge = np.linspace(0, 1, 11)[:, None]
        for a, b in zip(inner.vertices, np.roll(inner.vertices, -1, axis=0), strict=True):
            assert np.all(sole.signed_distance(a + edge * (b - a)) >= margin - 1e-12)
        # the offset region is the set of points `margin` inside: a point just inside it is
        np.testing.assert_allclose(inner.vertices[:, 0].max(), 0.09 - margin, atol=1e-12)


def test_inset_of_an_interval_and_too_large_margins():
    foot = pp.Support.interval(1, -0.05, 0.25)
    np.testing.assert_allclose(foot.inset(0.05).vertices[:, 0], [0.0, 0.2])
    with pytest.raises(pp.ModelError, match="leaves no support"):
        foot.inset(0.16)
    square = pp.Support.polygon([[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])
    with pytest.raises(pp.ModelError, match=r"smallest width 0\.100 m"):
        square.inset(0.05)
    assert square.inset(0.0) is square


def com_support(overrides=()):
    scenario = build_scenario(load_config(TALOS, ["variants=null", *overrides]))
    field = next(f for f in scenario.composer.fields if isinstance(f, pp.ComField))
    field.start(RobotState(scenario.robot).update(scenario.robot.q0), 0.0)
    return field.support


def test_auto_margin_is_the_default_for_a_robot_held_by_its_feet():
    soles = com_support(["support.margin=0"])
    auto = com_support()
    np.testing.assert_array_equal(auto.vertices, com_support(["support.margin=auto"]).vertices)
    inset = AUTO_MARGIN_SHARE * soles.width  # Talos: 0.2 x 211 mm
    assert 0.04 < inset < 0.045
    np.testing.assert_allclose(soles.signed_distance(auto.vertices), inset, atol=1e-12)
    explicit = com_support(["support.margin=0.01"])
    np.testing.assert_allclose(soles.signed_distance(explicit.vertices), 0.01, atol=1e-12)


def test_the_planar_body_keeps_the_papers_support():
    fig3 = load_config(ROOT / "configs" / "paper" / "fig3.yaml", ["adaptation=null"])
    support = build_scenario(fig3).support
    np.testing.assert_allclose(support.vertices[:, 0], [-0.05, 0.25])
    auto = load_config(ROOT / "configs" / "paper" / "fig3.yaml", ["support.margin=auto"])
    np.testing.assert_allclose(build_scenario(auto).support.vertices[:, 0], [0.01, 0.19])


def test_a_margin_that_leaves_no_support_names_the_key():
    with pytest.raises(pp.ConfigError, match=r"support\.margin") as info:
        com_support(["support.margin=0.2"])
    assert "leaves no support" in str(info.value)
    with pytest.raises(pp.ConfigError, match=r"support\.margin.*'auto'"):
        load_config(TALOS, ["support.margin=wide"])
