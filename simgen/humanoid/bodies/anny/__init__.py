"""Anny bodies: a MakeHuman-derived mesh (Anny, CC0 data) skinned to the simulated skeleton.

An ``AnnyBody`` is a phenotype (Anny's six default phenotypes, each in [0, 1]) and a uniform scale. Building it
(``build_anny``) evaluates the shipped rest-shape basis (``basis``) and derives everything else from that
mesh, so joint labels sit where the mesh's joints are:

- the skeleton's joint centres are Anny's bone heads (hips, knees, ankles, toe bases, shoulders, elbows, wrists,
  spine, neck, head); Anny's 104 bones map onto the skeleton's 21 bodies, the twist bones, spine subdivisions,
  clavicles, fingers and toes merged into the body that moves them (``topology.bone_body``);
- the face sites (nose, eyes, ears) and the head top come from mesh vertices, a few millimetres inside the
  surface; the foot and hand ends from the toe and finger bones;
- collision geoms (for inverse kinematics, ground contact and falls) are fitted to each body's vertices, the
  mass is the mesh volume at the density of the human body, spread with the de Leva segment shares.

Anny's own rest pose (arms down at ~45 degrees, elbows a little bent) is the skin's bind configuration: every
skeleton body has a bind pose there, its -z axis along its segment for the limbs, so the skeleton's rest pose
(all hinges 0: upright, arms hanging, see ``simgen.humanoid.joints``) follows by linear blend skinning like any
other pose. The surface is one MuJoCo ``<skin>`` per skeleton body (triangles go to the body that dominates
their weights), so a rendered pixel tells the labeller which body part it shows, as a geom does for the lofted
body. The bodies' vertex weights are the sums of Anny's weights of the bones merged into them: skinned with the
skeleton's body poses, the vertices equal Anny's own linear blend skinning of the same pose (merged bones at
identity relative to their body).

Frames: the skeleton's, metres, z up, facing +x, the body's left at +y, soles at z = 0 in the rest pose.

The provider's modules, each building on the ones before it:

- ``basis``: the shipped rest-shape basis (``data/anny_basis.npz``) and its phenotypes;
- ``topology``: bones -> skeleton bodies, merged weights, landmark vertices (phenotype-independent);
- ``skeleton_fit``: joint sites and collision geoms fitted to a mesh; ``surface``: the rest-pose ``BodyMesh``
  its looks paint;
- ``build``: ``build_anny`` (mesh, bind and rest poses, skeleton; cached in memory and on disk);
- ``body``: ``AnnyBody`` and ``sample_anny_body``;
- ``looks_adapter``: its appearance (a looks ``Look``, or a lofted ``Appearance`` as flat colours);
- ``mujoco_skins``: the MuJoCo skins, texture and accessories (``add_anny_visuals``).
"""

from simgen.humanoid.bodies.anny.body import AnnyBody, age_years, anny_age, fit_stature, sample_anny_body
from simgen.humanoid.bodies.anny.build import AnnyBuild, anny_skeleton, build_anny
from simgen.humanoid.bodies.anny.looks_adapter import anny_look
from simgen.humanoid.bodies.anny.mujoco_skins import add_anny_visuals

__all__ = [
    "AnnyBody",
    "AnnyBuild",
    "add_anny_visuals",
    "age_years",
    "anny_age",
    "anny_look",
    "anny_skeleton",
    "build_anny",
    "fit_stature",
    "sample_anny_body",
]
