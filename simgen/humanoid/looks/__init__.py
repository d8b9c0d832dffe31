"""Appearance of Anny bodies: looks sampled by seed, UV textures painted by region, hair and accessories.

Painting code here is numpy / OpenCV only (no mujoco, no torch). ``mesh.BodyMesh`` is the body surface the
bodies side hands over; ``sample_look(seed)`` draws a ``Look``; ``paint_texture(look, mesh)`` paints its UV
texture; ``accessories(look, mesh)`` builds its hair, headwear, glasses, bags and loose garments.
"""

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.body_mesh import LANDMARKS, REGION_INDEX, REGIONS, BodyMesh
from simgen.humanoid.looks.look import Look, look_from_dict, look_to_dict
from simgen.humanoid.looks.paint import paint_texture
from simgen.humanoid.looks.sample import sample_look
from simgen.humanoid.looks.wear import accessories

__all__ = ["LANDMARKS", "REGIONS", "REGION_INDEX", "Accessory", "BodyMesh", "Look", "accessories",
           "look_from_dict", "look_to_dict", "paint_texture", "sample_look"]
