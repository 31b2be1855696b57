"""The terminal-attractor moving target (eqs. 1-2) in closed form."""

import numpy as np
import pytest

from pmp_pin.errors import TaskError
from pmp_pin.moving_target import MovingTarget, go_signal, rho, rho_ddot, rho_dot


def test_closed_form_solves_eq1_with_the_terminal_attractor_go():
    # dp/dt = K_t (target - p) Go(t), Go = rho_dot / (1 - rho) / T, K_t = 1: integrate with RK4 up to
    # just before T (Go diverges at T) and compare with p0 + (target - p0) rho.
    p0, goal, T = np.array([0.1, -0.2]), np.array([0.5, 0.1]), 0.8
    target = MovingTarget(p0, goal, 0.0, T)

    def f(t, p):
        return (goal - p) * go_signal(t / T) / T

    p, t, h = p0.copy(), 0.0, 1e-4
    while t < 0.95 * T:
        k1 = f(t, p)
        k2 = f(t + h / 2, p + h / 2 * k1)
        k3 = f(t + h / 2, p + h / 2 * k2)
        k4 = f(t + h, p + h * k3)
        p, t = p + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
    np.testing.assert_allclose(p, target.position(t), rtol=0, atol=2e-13)  # measured: 7e-15


def test_arrives_at_exactly_T_with_zero_speed_and_stays():
    target = MovingTarget(np.zeros(3), np.array([0.3, 0.0, -0.2]), 0.5, 1.5)
    np.testing.assert_allclose(target.position(0.5), 0.0)
    np.testing.assert_allclose(target.position(0.2), 0.0)  # before the Go signal
    np.testing.assert_allclose(target.position(2.0), target.goal, atol=1e-15)
    np.testing.assert_allclose(target.position(5.0), target.goal)
    np.testing.assert_allclose(target.velocity(2.0), 0.0)
    np.testing.assert_allclose(target.velocity(0.5), 0.0)


def test_bell_shaped_speed_peaks_at_half_time_with_1_875_d_over_T():
    d, T = 0.43, 1.0
    target = MovingTarget(np.zeros(2), np.array([d, 0.0]), 0.0, T)
    t = np.linspace(0, T, 2001)
    speed = np.array([np.linalg.norm(target.velocity(x)) for x in t])
    assert t[np.argmax(speed)] == pytest.approx(T / 2)
    assert speed.max() == pytest.approx(1.875 * d / T)
    assert target.peak_speed == pytest.approx(1.875 * d / T)
    rising = np.diff(speed[: len(t) // 2])
    assert np.all(rising >= 0) and np.all(np.diff(speed[len(t) // 2 :]) <= 0)
    np.testing.assert_allclose(speed, speed[::-1], atol=1e-12)  # symmetric bell


def test_derivatives_of_rho_by_finite_differences():
    d = np.linspace(0.01, 0.99, 50)
    h = 1e-6
    # measured: 1e-9 and 6e-10 (rounding over h)
    fd = (rho(d + h) - rho(d - h)) / (2 * h)
    np.testing.assert_allclose(rho_dot(d), fd, rtol=0, atol=3e-8)
    fd = (rho_dot(d + h) - rho_dot(d - h)) / (2 * h)
    np.testing.assert_allclose(rho_ddot(d), fd, rtol=0, atol=2e-8)
    assert rho(0.0) == 0 and rho(1.0) == 1 and rho(0.5) == pytest.approx(0.5)


def test_duration_must_be_positive():
    with pytest.raises(TaskError, match="duration"):
        MovingTarget(np.zeros(2), np.ones(2), 0.0, 0.0)
