"""Compiled kernels (pmp_pin/kernels/linalg.py, fields.py): the implicit step's linear solve and the rotation log.

``implicit_solve`` solves ``(I + dt C K) dq = dt C tau``: by Cholesky on the lower triangle of a
symmetric ``K`` (after the change of variables ``S = sqrt(dt C)``), by LU otherwise or when Cholesky
fails; a singular system gives NaN. ``log3`` is the rotation vector, checked against SciPy near
0 and near pi, where the formula changes.
"""

import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from pmp_pin.kernels import implicit_solve, log3


def solve(stiff, compliance, tau, dt, symmetric):
    n = len(tau)
    dq, lhs = np.zeros(n), np.zeros((n, n))
    largest = implicit_solve(stiff, compliance, tau, dt, lhs, symmetric, dq)
    return dq, largest


def reference(stiff, compliance, tau, dt):
    n = len(tau)
    return np.linalg.solve(np.eye(n) + dt * compliance[:, None] * stiff, dt * compliance * tau)


def spd(rng, n, scale=1e4):
    a = rng.normal(size=(n, n))
    return scale * (a @ a.T / n + 0.1 * np.eye(n))


# ------------------------------------------------------------------------------ implicit_solve
@pytest.mark.parametrize("n", [1, 7, 40])
def test_cholesky_and_lu_agree_on_symmetric_positive_definite_systems(n):
    rng = np.random.default_rng(n)
    stiff, tau = spd(rng, n), rng.normal(scale=50.0, size=n)
    compliance = rng.uniform(0.1, 2.0, size=n)
    compliance[0] = 0.0  # a row that does not yield (S = 0 there)
    dt = 5e-3
    expected = reference(stiff, compliance, tau, dt)
    chol, largest = solve(stiff, compliance, tau, dt, True)
    lu, _ = solve(stiff, compliance, tau, dt, False)
    scale = np.abs(expected).max()  # measured: within 1e-16 x scale x n of LAPACK
    np.testing.assert_allclose(chol, expected, rtol=0, atol=1e-15 * scale * n)
    np.testing.assert_allclose(lu, expected, rtol=0, atol=1e-15 * scale * n)
    assert chol[0] == 0.0 and largest == np.abs(chol).max()


def test_the_symmetric_path_reads_only_the_lower_triangle():
    # What tells the Cholesky path from LU: the strict upper triangle of K is never read.
    rng = np.random.default_rng(1)
    n = 6
    stiff, tau, compliance = spd(rng, n), rng.normal(size=n), rng.uniform(0.5, 1.5, n)
    garbage = stiff + np.triu(rng.normal(scale=1e5, size=(n, n)), 1)
    expected = reference(stiff, compliance, tau, 1e-2)
    np.testing.assert_allclose(solve(garbage, compliance, tau, 1e-2, True)[0], expected, rtol=5e-14)
    # the LU path reads all of K: it solves the unsymmetric system it is given
    np.testing.assert_allclose(
        solve(garbage, compliance, tau, 1e-2, False)[0],
        reference(garbage, compliance, tau, 1e-2),
        rtol=1e-14,
    )


def test_lu_solves_unsymmetric_systems_and_takes_over_from_a_failed_cholesky():
    rng = np.random.default_rng(2)
    n = 9
    tau, compliance, dt = rng.normal(size=n), rng.uniform(0.5, 1.5, n), 1e-2
    # a balance force acting at a frame: K is not symmetric
    unsymmetric = spd(rng, n) + rng.normal(scale=3e3, size=(n, n))
    np.testing.assert_allclose(
        solve(unsymmetric, compliance, tau, dt, False)[0],
        reference(unsymmetric, compliance, tau, dt),
        rtol=2e-14,
    )
    # a zero first pivot (I + K = [[0, 1], [1, 1]]): LU must swap rows
    swap = np.array([[-1.0, 1.0], [1.0, 0.0]])
    for symmetric in (True, False):
        dq, _ = solve(swap, np.ones(2), np.array([1.0, 2.0]), 1.0, symmetric)
        np.testing.assert_allclose(dq, [1.0, 1.0], rtol=1e-15)  # [[0, 1], [1, 1]] x = [1, 2]
    # symmetric but indefinite: I + S K S is not positive definite, Cholesky fails, LU answers
    indefinite = spd(rng, n) - 2.5e4 * np.eye(n) * (np.arange(n) % 2)
    lhs_eig = np.linalg.eigvalsh(
        np.eye(n) + dt * np.sqrt(compliance)[:, None] * indefinite * np.sqrt(compliance)[None, :]
    )
    assert lhs_eig.min() < 0, "the test needs a system Cholesky cannot factor"
    np.testing.assert_allclose(
        solve(indefinite, compliance, tau, dt, True)[0],
        reference(indefinite, compliance, tau, dt),
        rtol=2e-14,
    )


def test_a_singular_system_gives_nan():
    # I + K = [[1, 2], [2, 4]] (dt = C = 1): rank 1, Cholesky fails, LU finds a zero pivot
    stiff = np.array([[0.0, 2.0], [2.0, 3.0]])
    for symmetric in (True, False):
        dq, largest = solve(stiff, np.ones(2), np.array([1.0, -1.0]), 1.0, symmetric)
        assert math.isnan(largest) and np.isnan(dq).all()


# ------------------------------------------------------------------------------ log3
AXES = [
    np.array([1.0, 0.0, 0.0]),
    np.array([1.0, -1.0, 0.0]) / math.sqrt(2),
    np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81]),
    np.array([1e-7, -1.0, 1e-9]) / np.linalg.norm([1e-7, -1.0, 1e-9]),
]
# [rad] the formula changes at 1e-6 and at pi - 1e-3
ANGLES = [
    0.0,
    1e-9,
    5e-7,
    1e-6 - 1e-12,
    1e-6 + 1e-12,
    0.3,
    2.0,
    math.pi - 1e-3 - 1e-9,
    math.pi - 1e-3 + 1e-9,
    math.pi - 1e-4,
    math.pi - 1e-6,
    math.pi - 1e-8,
    math.pi - 1e-12,
]


def rotvec_error(got, rot):
    """Distance of a rotation vector to SciPy's for ``rot`` (either sign at exactly pi)."""
    ref = Rotation.from_matrix(rot).as_rotvec()
    err = np.linalg.norm(got - ref)
    if abs(np.linalg.norm(ref) - math.pi) < 1e-12:
        err = min(err, np.linalg.norm(got + ref))
    return err


@pytest.mark.parametrize("angle", ANGLES)
def test_log3_matches_scipy_near_zero_and_near_pi(angle):
    # measured: relative errors <= 3e-16 (|log3 - SciPy| / angle) and |exp(log3) - R| <= 9e-16
    rng = np.random.default_rng(7)
    axes = AXES + list(
        rng.normal(size=(20, 3)) / np.linalg.norm(rng.normal(size=(20, 3)), axis=1)[:, None]
    )
    for axis in axes:
        axis = axis / np.linalg.norm(axis)
        rot = Rotation.from_rotvec(angle * axis).as_matrix()
        got = log3(np.ascontiguousarray(rot))
        assert rotvec_error(got, rot) <= 1e-14 * angle, axis
        assert np.abs(pin.exp3(got) - rot).max() < 5e-15, axis


def test_log3_at_exactly_pi():
    # Half turns: the rotation vector is +-pi k; the kernel must give one whose exponential is R.
    for axis in AXES:
        rot = 2 * np.outer(axis, axis) - np.eye(3)  # exactly pi about ``axis``
        got = log3(np.ascontiguousarray(rot))
        assert np.linalg.norm(got) == pytest.approx(math.pi, rel=1e-15, abs=0)
        np.testing.assert_allclose(pin.exp3(got), rot, rtol=0, atol=1e-15)
