"""The lofted body: a skeleton from segment dimensions (``BodyParams``) and one rigid visual mesh per segment.

The cheap baseline body of the sim-to-real ladder (``humanoid.body_model: lofted``). Its modules, in the order
they build on each other:

- ``params``: ``BodyParams`` (height, proportions, girth, joint limits), ``sample_body`` and the metric
  ``dimensions``;
- ``loft``: closed meshes lofted through superelliptic rings; ``shapes``: the segment sizes, torso and head
  profiles and the head, hand and shoe meshes;
- ``skeleton``: joint centres, sites and collision geoms (``lofted_skeleton``);
- ``appearance``: the flat-colour ``Appearance`` (garments, skin, hair) and its MuJoCo materials;
- ``visuals``: the meshes, face primitives and hair on the skeleton's bodies (``add_lofted_visuals``).
"""

from simgen.humanoid.bodies.lofted.appearance import Appearance, Garment, lofted_appearance, sample_appearance
from simgen.humanoid.bodies.lofted.params import (
    BodyParams,
    Dimensions,
    dimensions,
    params_from_dict,
    params_to_dict,
    sample_body,
)
from simgen.humanoid.bodies.lofted.skeleton import lofted_skeleton
from simgen.humanoid.bodies.lofted.visuals import add_lofted_visuals

__all__ = [
    "Appearance",
    "BodyParams",
    "Dimensions",
    "Garment",
    "add_lofted_visuals",
    "dimensions",
    "lofted_appearance",
    "lofted_skeleton",
    "params_from_dict",
    "params_to_dict",
    "sample_appearance",
    "sample_body",
]
