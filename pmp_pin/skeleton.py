"""A robot as a stick figure: its bones (joint to child joint, joint to tip frame) and their ends.

One description of the kinematic tree's segments, read by the figures (:mod:`pmp_pin.plots`,
:mod:`pmp_pin.sweeps.figures`: world segments at a configuration) and by the offline scene
(:func:`pmp_pin.viewer.skeleton.skeleton_geometry`: cylinders attached to the parent joints).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
import pinocchio as pin


class Bone(NamedTuple):
    """One segment of the stick figure, from a joint's origin to a child joint or a tip frame.

    Attributes:
        parent: The joint the segment starts at (0: the world origin).
        joint: The child joint it ends at, or None.
        frame: The tip frame it ends at (when ``joint`` is None), or None.
    """

    parent: int
    joint: int | None = None
    frame: int | None = None

    def offset(self, model: pin.Model) -> np.ndarray:
        """Where the segment ends in its parent joint's frame at the neutral motion [m], shape (3,)."""
        if self.joint is not None:
            return model.jointPlacements[self.joint].translation
        assert self.frame is not None
        return model.frames[self.frame].placement.translation


def bones(model: pin.Model, tips: Iterable[int] = (), *, from_world: bool = False) -> list[Bone]:
    """The stick figure of ``model``: one bone per joint from its parent, then one per tip frame.

    Args:
        model: The kinematic model.
        tips: Frames whose segment from their joint is drawn too (end-effectors, feet).
        from_world: Also the bones from the world origin to the root joints (a fixed base's
            mounting); a floating base's root bone would join the robot to the world origin.
    """
    out = [
        Bone(int(model.parents[j]), joint=j)
        for j in range(1, model.njoints)
        if from_world or model.parents[j] > 0
    ]
    out += [Bone(int(model.frames[f].parentJoint), frame=f) for f in tips]
    return out


class Skeleton:
    """Joint positions of a robot's configurations: the world segments of its bones, and the tips.

    Args:
        robot: A :class:`pmp_pin.Robot`.
        scenario: What the run holds (its effectors' frames, ``focals``, and its ``feet`` are
            tips beside the end-effector).
    """

    def __init__(self, robot, scenario):
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        others = [f.frame_id for f in getattr(scenario, "focals", [])]  # task.effectors' frames
        self.tips = list(dict.fromkeys([robot.ee_frame_id, *others]))
        self.tips += [robot.frame_id(f) for f in (scenario.feet or [])]
        self.bones = bones(self.model, self.tips, from_world=not robot.floating_base)

    def segments(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """World segments ``(a, b)`` [m] of the kinematic tree at ``q``."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        return [
            (
                data.oMi[b.parent].translation.copy(),
                (
                    data.oMi[b.joint] if b.joint is not None else data.oMf[b.frame]
                ).translation.copy(),
            )
            for b in self.bones
        ]

    def joints(self, q: np.ndarray) -> np.ndarray:
        """World positions of the joints [m], shape (njoints - 1, 3) (call after ``segments``)."""
        return np.array([self.data.oMi[j].translation for j in range(1, self.model.njoints)])

    def frame_path(self, qs: np.ndarray, frame: int) -> np.ndarray:
        """World positions of a frame along a trajectory [m], shape (N, 3)."""
        out = np.empty((len(qs), 3))
        for i, q in enumerate(qs):
            pin.framesForwardKinematics(self.model, self.data, q)
            out[i] = self.data.oMf[frame].translation
        return out
