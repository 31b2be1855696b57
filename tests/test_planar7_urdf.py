"""The paper's planar body as a URDF: generation, masses, and eqs. 7-9 against Pinocchio."""

import importlib.util
import math

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import JOINTS, PLANAR_URDF, ROOT

TABLES = yaml.safe_load((ROOT / "urdf" / "planar7_tables.yaml").read_text())
L = np.array([row["length"] for row in TABLES["links"]])
M = np.array([row["mass"] for row in TABLES["links"]])


def _generator():
    spec = importlib.util.spec_from_file_location("gen", ROOT / "tools" / "generate_planar7.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def eq7_jacobian(q):
    """Eq. 7: J_i = J_{i+1} + L_i [-S_i, C_i], S_i = sin(q_1 + ... + q_i)."""
    a = np.cumsum(q)
    cols = L[:, None] * np.stack([-np.sin(a), np.cos(a)], axis=1)
    return np.cumsum(cols[::-1], axis=0)[::-1].T  # (2, 7)


def eq89_com(q):
    """Eqs. 8-9: joints p_j(i+1) = p_j(i) + L_i [C_i, S_i], link CoMs at the midpoints."""
    a = np.cumsum(q)
    dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
    joints = np.vstack([[0.0, 0.0], np.cumsum(L[:, None] * dirs, axis=0)])[:-1]
    centers = joints + 0.5 * L[:, None] * dirs
    return (M[:, None] * centers).sum(axis=0) / M.sum()


@pytest.fixture(scope="module")
def model():
    return pin.buildModelFromUrdf(str(PLANAR_URDF))


def test_regenerating_gives_the_same_file():
    assert _generator().generate() == PLANAR_URDF.read_text()


def test_tables_respect_the_rod_inertia_check():
    # method.md: the printed Table 1 is misaligned; I = m L^2 / 12 identifies the right alignment.
    for row in TABLES["links"]:
        rod = row["mass"] * row["length"] ** 2 / 12
        if row["name"] in ("leg", "thigh", "pelvis", "forearm"):
            assert row["inertia"] == pytest.approx(rod, abs=5e-5), row["name"]  # 4 decimals


def test_total_mass_is_75_5_kg(model):
    assert pin.computeTotalMass(model) == pytest.approx(75.5, abs=1e-9)


def test_joints_limits_and_frames(model):
    assert list(model.names)[1:] == list(JOINTS)
    lo = np.degrees(model.lowerPositionLimit)
    hi = np.degrees(model.upperPositionLimit)
    np.testing.assert_allclose(lo, [45, -10, -30, -140, -210, 0, -15])
    np.testing.assert_allclose(hi, [100, 120, 45, 15, 10, 120, 45])
    for frame in ("hand_tip", "pelvis_center", "foot"):
        assert model.existFrame(frame)
    for j in range(1, model.njoints):
        assert model.joints[j].shortname() == "JointModelRX"


def test_inertias_about_x_are_the_table_values(model):
    for j, row in enumerate(TABLES["links"], start=1):
        inertia = model.inertias[j]
        assert inertia.mass == pytest.approx(row["mass"])
        assert inertia.inertia[0, 0] == pytest.approx(row["inertia"])
        np.testing.assert_allclose(inertia.lever, [0, row["length"] / 2, 0])


def test_hand_jacobian_is_eq7_and_com_is_eq89(model):
    data = model.createData()
    fid = model.getFrameId("hand_tip")
    rng = np.random.default_rng(7)
    for _ in range(25):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jac[1:3], eq7_jacobian(q), atol=1e-12)
        np.testing.assert_allclose(jac[0], 0.0, atol=1e-12)  # no motion along x
        com = pin.centerOfMass(model, data, q)
        np.testing.assert_allclose(com[1:], eq89_com(q), atol=1e-12)
        a = np.cumsum(q)
        tip = (L[:, None] * np.stack([np.cos(a), np.sin(a)], axis=1)).sum(axis=0)
        np.testing.assert_allclose(data.oMf[fid].translation[1:], tip, atol=1e-12)


def test_pelvis_center_jacobian_is_eq12_with_l1(model):
    # The printed eq. 12 drops L_1 in J_c(1); the frame Jacobian has it.
    data = model.createData()
    fid = model.getFrameId("pelvis_center")
    q = np.radians([85, 10, -5, -10, -120, 90, 0])
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[1:3, :3]
    a = np.cumsum(q)
    col = lambda i, scale: scale * np.array([-math.sin(a[i]), math.cos(a[i])])  # noqa: E731
    j3 = col(2, 0.5 * L[2])
    j2 = j3 + col(1, L[1])
    j1 = j2 + col(0, L[0])
    np.testing.assert_allclose(jac, np.stack([j1, j2, j3], axis=1), atol=1e-12)
    np.testing.assert_allclose(
        pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, 3:], 0
    )
