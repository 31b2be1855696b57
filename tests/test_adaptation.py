"""Compliance adaptation (pmp_pin/adaptation.py): the descent on toy objectives, and soft_peak.

The toys stand in for the plans: ``evaluate`` reads the log-compliance of each group back from
the compliance vector the :class:`Adapter` passes, and returns an :class:`Outcome` known in closed
form, so every accepted step, step size and evaluation count below is computed by hand from the
module's step rule (``x <- clip(x - a g / |g|_inf)``, ``a`` halved up to 5 times until the objective
decreases, then grown by 1.5 up to ``4 x step_size``).
"""

import math

import numpy as np
import pytest

from pmp_pin.adaptation import Adapter, Outcome, soft_peak
from pmp_pin.errors import DivergenceError


def toy(f, base, groups, *, margin=None, diverges=None, seen=None):
    """An ``evaluate`` whose Q_peak (and surrogate) is ``f(x)``, ``x`` the groups' log-compliance.

    ``margin(x)`` gives the CoM margin (default: inf), ``diverges(x)`` raises DivergenceError.
    ``seen`` collects every x evaluated.
    """

    def evaluate(c):
        x = []
        for idx in groups:
            ratio = np.asarray(c)[idx] / base[idx]
            assert np.ptp(np.log(ratio)) < 1e-12, "a group's dofs share one compliance factor"
            x.append(math.log(ratio[0]))
        x = np.array(x)
        if seen is not None:
            seen.append(x)
        if diverges is not None and diverges(x):
            raise DivergenceError("toy plan blew up")
        value = float(f(x))
        com = math.inf if margin is None else float(margin(x))
        return Outcome(
            q_peak=value, surrogate=value, final_error=0.0, com_margin=com, rom_margin=1.0
        )

    return evaluate


def log_cvecs(result):
    return np.array([h.log_cvec for h in result.history])


# ------------------------------------------------------------------------------ line search
def test_line_search_halves_until_the_objective_decreases():
    # f = 1 + (x - 0.1)^2 on one group of two dofs (base compliance 2).
    # Step 1 at x = 0: forward difference (f(0.02) - f(0)) / 0.02 = -0.18, direction -1; trials
    # x = 0.5 (f = 1.16), 0.25 (1.0225) rejected, 0.125 (1.000625 < 1.01) accepted: a = 0.125,
    # 1 + 1 + 3 = 5 plans. Then a = 1.5 x 0.125 = 0.1875. Step 2 at x = 0.125: difference
    # (f(0.145) - f(0.125)) / 0.02 = +0.07, direction +1; trials x = -0.0625, 0.03125 rejected,
    # 0.078125 (f = 1.000478... < 1.000625) accepted: a = 0.046875, 5 + 1 + 3 = 9 plans.
    base, groups = np.array([2.0, 2.0]), [np.array([0, 1])]
    calls = []
    adapter = Adapter(
        toy(lambda x: 1 + (x[0] - 0.1) ** 2, base, groups),
        base,
        groups,
        steps=2,
        step_size=0.5,
        fd_step=0.02,
        progress=lambda step, q_peak: calls.append((step, q_peak)),
    )
    result = adapter.run()
    assert log_cvecs(result)[:, 0].tolist() == [0.0, 0.125, 0.078125]
    assert [h.step_size for h in result.history] == [0.5, 0.125, 0.046875]
    assert [h.evaluations for h in result.history] == [1, 5, 9]
    assert result.evaluations == 9 and result.stop_reason == "2 steps done"
    assert calls == [(1, 1 + 0.025**2), (2, 1 + 0.021875**2)]
    assert result.best == 2 and result.adapted.q_peak == pytest.approx(
        1 + 0.021875**2, rel=1e-15, abs=0
    )


def test_line_search_gives_up_after_five_halvings():
    # f = 1 + |x|: the forward difference at 0 is +1, so every trial x = -a, -a/2, ... -a/32
    # increases f: 1 + 1 + 6 plans, no step taken, the start is the result.
    base, groups = np.ones(1), [np.array([0])]
    seen = []
    result = Adapter(
        toy(lambda x: 1 + abs(x[0]), base, groups, seen=seen), base, groups, step_size=0.5
    ).run()
    assert result.stop_reason == "line search found no decrease"
    assert len(result.history) == 1 and result.best == 0 and result.evaluations == 8
    np.testing.assert_allclose(np.array(seen[2:])[:, 0], -0.5 / 2.0 ** np.arange(6), rtol=1e-14)


def test_central_differences_take_the_exact_quadratic_gradient():
    # f = 1 + (x0 - 0.3)^2 + 4 (x1 + 0.2)^2: the central difference is the exact gradient
    # (-0.6, 1.6) at 0, direction (-0.375, 1); x = (0.1875, -0.5) gives f = 1.3727 > 1.25, rejected;
    # a = 0.25 gives x = (0.09375, -0.25), f = 1.0525, accepted (1 + 4 + 2 = 7 plans). The forward
    # difference (-0.58, 1.68) would give x0 = 0.0863.
    base, groups = np.ones(2), [np.array([0]), np.array([1])]
    f = lambda x: 1 + (x[0] - 0.3) ** 2 + 4 * (x[1] + 0.2) ** 2  # noqa: E731
    result = Adapter(toy(f, base, groups), base, groups, steps=1, gradient="central").run()
    np.testing.assert_allclose(result.history[1].log_cvec, [0.09375, -0.25], rtol=1e-9)
    assert result.history[1].step_size == 0.25 and result.evaluations == 7


def test_a_diverging_plan_is_rejected_like_an_increase():
    # f = 1 + (x - 1)^2, but plans with x > 0.3 diverge. From 0 (direction +1): x = 0.5
    # diverges, x = 0.25 accepted; a = 0.375: x = 0.625, 0.4375, 0.34375 diverge, 0.296875 is
    # accepted; its forward difference needs x = 0.316875, which diverges: the gradient is
    # undefined and the descent stops there.
    base, groups = np.ones(1), [np.array([0])]
    evaluate = toy(lambda x: 1 + (x[0] - 1) ** 2, base, groups, diverges=lambda x: x[0] > 0.3)
    result = Adapter(evaluate, base, groups, steps=5).run()
    assert log_cvecs(result)[:, 0].tolist() == [0.0, 0.25, 0.296875]
    assert result.stop_reason == "zero or undefined gradient"
    with pytest.raises(DivergenceError, match="Cvec = 1 diverged"):
        Adapter(toy(lambda x: 1.0, base, groups, diverges=lambda x: True), base, groups).run()


# ------------------------------------------------------------------------------ clipping
def linear_toy():
    """f = 100 + 10 x0 - 0.1 x1: the descent pushes group 0 down without end."""
    base, groups = np.ones(2), [np.array([0]), np.array([1])]
    return toy(lambda x: 100 + 10 * x[0] - 0.1 * x[1], base, groups), base, groups


def test_the_step_grows_and_the_smallest_compliance_is_clipped():
    # Direction (1, -0.01) throughout; every trial decreases f until the clip binds: steps
    # a = 0.5, 0.75, 1.125, 1.6875, then 2 = 4 x step_size (the cap). x0 = -0.5, -1.25, -2.375,
    # -4.0625, then -6.0625 clipped up to x1 + log(1e-2) (x1 = 0.060625). From there every trial
    # is clipped back and raises f (x1 grows): the line search fails after 6 trials.
    # Plans: 1 + 5 x (2 + 1) + (2 + 6) = 24.
    evaluate, base, groups = linear_toy()
    result = Adapter(evaluate, base, groups, step_size=0.5, min_compliance=1e-2).run()
    x = log_cvecs(result)
    x1 = 0.005 * np.array([0, 1, 2.5, 4.75, 8.125, 12.125])
    x0 = np.r_[-np.array([0, 0.5, 1.25, 2.375, 4.0625]), x1[-1] + math.log(1e-2)]
    np.testing.assert_allclose(x, np.column_stack([x0, x1]), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(
        [h.step_size for h in result.history], [0.5, 0.5, 0.75, 1.125, 1.6875, 2.0], rtol=1e-12
    )
    assert result.stop_reason == "line search found no decrease" and result.evaluations == 24
    cvec = np.array([h.cvec for h in result.history])  # reported relative to the largest
    assert cvec.min() == pytest.approx(1e-2, rel=1e-12, abs=0)
    assert np.all(cvec >= 1e-2 * (1 - 1e-12)) and np.all(cvec.max(axis=1) == 1.0)
    assert result.best == 5


@pytest.mark.skipif(
    "fork" not in __import__("multiprocessing").get_all_start_methods(), reason="needs fork"
)
def test_the_history_does_not_depend_on_the_workers():
    evaluate, base, groups = linear_toy()
    one = Adapter(evaluate, base, groups, min_compliance=1e-2, workers=1).run()
    two = Adapter(evaluate, base, groups, min_compliance=1e-2, workers=2).run()
    assert [h.as_dict() for h in one.history] == [h.as_dict() for h in two.history]
    assert (one.best, one.evaluations, one.stop_reason) == (
        two.best,
        two.evaluations,
        two.stop_reason,
    )


# ------------------------------------------------------------------------------ the result
@pytest.mark.parametrize("limit", [1.5, 2.5])
def test_the_result_is_the_lowest_feasible_peak_not_the_lowest_peak(limit):
    # f = 1 + (x - 3)^2 descends toward x = 3, but plans with x > limit lose the CoM margin
    # by 10 um: still accepted (a penalty of 1e-5 x scale), never the result.
    base, groups = np.ones(1), [np.array([0])]
    margin = lambda x: 0.01 if x[0] <= limit else -1e-5  # noqa: E731
    evaluate = toy(lambda x: 1 + (x[0] - 3) ** 2, base, groups, margin=margin)
    result = Adapter(evaluate, base, groups, steps=8).run()
    x = log_cvecs(result)[:, 0]
    q_peak = np.array([h.q_peak for h in result.history])
    feasible = x <= limit
    assert not feasible.all(), "the descent must cross the limit for the test to mean anything"
    assert q_peak[~feasible].min() < q_peak[feasible].min()
    assert result.best == int(np.flatnonzero(feasible)[np.argmin(q_peak[feasible])])
    assert result.adapted.com_margin == 0.01
    assert result.reduction == pytest.approx(1 - q_peak[result.best] / 10.0, rel=1e-12, abs=0)


# ------------------------------------------------------------------------------ soft_peak
def test_soft_peak_closed_forms():
    # S = s T log sum exp(|tau| / (s T)), m = max |tau|, N values:
    # N = 1: S = m exactly; all equal: S = m + s T log N (the upper bound);
    # two values a > b: S = a + s T log(1 + exp(-(a - b) / (s T))).
    s, temperature = 50.0, 0.02
    st = s * temperature
    assert soft_peak(np.array([-7.5]), s, temperature) == pytest.approx(7.5, rel=1e-15, abs=0)
    same = np.full((4, 5), -3.0)
    assert soft_peak(same, s, temperature) == pytest.approx(3 + st * math.log(20), rel=1e-15, abs=0)
    a, b = 4.0, 3.2
    two = soft_peak(np.array([[b], [-a]]), s, temperature)
    assert two == pytest.approx(a + st * math.log1p(math.exp(-(a - b) / st)), rel=1e-15, abs=0)
    # scaling tau and s together scales S; the sign of tau does not matter
    tau = np.random.default_rng(4).normal(scale=20.0, size=(7, 30))
    assert soft_peak(3 * tau, 3 * s, temperature) == pytest.approx(
        3 * soft_peak(tau, s, temperature), rel=1e-14, abs=0
    )
    assert soft_peak(-tau, s, temperature) == soft_peak(tau, s, temperature)


def test_soft_peak_bounds_and_its_small_temperature_limit():
    # m <= S <= m + s T log N, and S - m <= s T (N - 1) exp(-gap / (s T)) with ``gap`` the
    # distance of the runner-up to the max: S -> max |tau| as T -> 0.
    tau = np.random.default_rng(5).normal(scale=30.0, size=(7, 40))
    m, n = np.abs(tau).max(), tau.size
    gap = m - np.sort(np.abs(tau).ravel())[-2]
    s = m
    for temperature in (1.0, 0.1, 0.02, 1e-3, 1e-4):
        st = s * temperature
        soft = soft_peak(tau, s, temperature)
        assert m <= soft <= m + st * math.log(n) * (1 + 1e-15)
        assert soft - m <= st * (n - 1) * math.exp(-gap / st) * (1 + 1e-12) + 1e-15 * m
    assert soft_peak(tau, s, 1e-4) == pytest.approx(m, rel=1e-15, abs=0)
    # no overflow: |tau| / (s T) = 1e7 here, and the runner-up 1 N m below adds exp(-1000) = 0
    big = np.array([1e4, -2e3, 9.999e3])
    assert soft_peak(big, 1.0, 1e-3) == 1e4
