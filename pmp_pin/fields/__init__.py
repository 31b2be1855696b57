"""Force fields: each maps the robot state to a joint torque of shape (nv,) and a potential."""

from .base import Field
from .com import ComField
from .feet import FootAnchorField
from .focal import FocalField
from .gaze import GazeField
from .rom import RomField

__all__ = ["ComField", "Field", "FocalField", "FootAnchorField", "GazeField", "RomField"]
