"""Appearance of Anny bodies: looks sampled by seed, UV textures painted by region, hair and accessories.

Painting code here is numpy / OpenCV only (no mujoco, no torch). ``mesh.BodyMesh`` is the body surface the
bodies side hands over.
"""

from simgen.humanoid.looks.mesh import LANDMARKS, REGION_INDEX, REGIONS, BodyMesh

__all__ = ["LANDMARKS", "REGIONS", "REGION_INDEX", "BodyMesh"]
