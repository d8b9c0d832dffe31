"""Motion capture: the `Clip` model, BVH and CMU ASF/AMC readers, a BVH writer and procedural motions."""

from simgen.mocap.clip import UNIT_SCALES, Z_UP_FROM_Y_UP, Clip, FKResult
from simgen.mocap.errors import MocapParseError

__all__ = ["Clip", "FKResult", "MocapParseError", "UNIT_SCALES", "Z_UP_FROM_Y_UP"]
