"""Motion capture: the `Clip` model, BVH and CMU ASF/AMC readers, a BVH writer and procedural motions.

See docs/mocap.md. Typical use::

    from simgen.mocap import read_bvh
    clip = read_bvh("mocap/walk.bvh").to_z_up()   # metres, MuJoCo axes
    fk = clip.forward_kinematics()                # positions (T, J, 3), rotations (T, J, 3, 3)
"""

from simgen.mocap.amc import read_amc, read_asf
from simgen.mocap.bvh import read_bvh, write_bvh
from simgen.mocap.clip import UNIT_SCALES, Z_UP_FROM_Y_UP, Clip, FKResult
from simgen.mocap.errors import MocapParseError

__all__ = [
    "Clip",
    "FKResult",
    "MocapParseError",
    "UNIT_SCALES",
    "Z_UP_FROM_Y_UP",
    "read_amc",
    "read_asf",
    "read_bvh",
    "write_bvh",
]
