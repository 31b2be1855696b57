"""A stick figure for a robot without visual geometry (a model built in code).

Each joint gets a sphere and each parent-to-child segment (and the end-effector's last segment) a
cylinder, as a ``pin.GeometryModel``: the scene then treats it like any URDF's visuals.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

JOINT_RADIUS = 0.025
"""[m] sphere at each joint."""
LINK_RADIUS = 0.012
"""[m] cylinder between joints."""
COLOR = np.array([0.55, 0.6, 0.7, 1.0])


def _segment(name: str, parent_joint: int, p_joint_child: np.ndarray) -> pin.GeometryObject | None:
    import coal

    length = float(np.linalg.norm(p_joint_child))
    if length < 1e-6:
        return None
    z_axis = p_joint_child / length
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), z_axis).matrix()
    placement = pin.SE3(rotation, 0.5 * p_joint_child)
    obj = pin.GeometryObject(name, parent_joint, placement, coal.Cylinder(LINK_RADIUS, length))
    obj.meshColor = COLOR
    return obj


def skeleton_geometry(model: pin.Model, end_effector_frame: int | None = None) -> pin.GeometryModel:
    """Spheres at the joints and cylinders along the segments of ``model``.

    Args:
        model: The kinematic model.
        end_effector_frame: A frame whose segment from its joint is drawn too.

    Returns:
        A geometry model attached to ``model``'s joints.
    """
    import coal

    from ..skeleton import bones

    tips = () if end_effector_frame is None else (end_effector_frame,)
    by_joint = {b.joint: b for b in bones(model, tips) if b.joint is not None}
    geom = pin.GeometryModel()
    for j in range(1, model.njoints):
        ball = pin.GeometryObject(
            f"{model.names[j]}_joint", j, pin.SE3.Identity(), coal.Sphere(JOINT_RADIUS)
        )
        ball.meshColor = COLOR
        geom.addGeometryObject(ball)
        if j in by_joint:
            seg = _segment(f"{model.names[j]}_link", by_joint[j].parent, by_joint[j].offset(model))
            if seg is not None:
                geom.addGeometryObject(seg)
    for bone in bones(model, tips)[len(by_joint) :]:  # the end-effector's last segment
        frame = model.frames[bone.frame]
        seg = _segment(f"{frame.name}_link", bone.parent, bone.offset(model))
        if seg is not None:
            geom.addGeometryObject(seg)
    return geom
