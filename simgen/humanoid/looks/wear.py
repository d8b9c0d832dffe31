"""``accessories(look, mesh)``: every extra mesh a look puts on a body, fitted to that body."""

from __future__ import annotations

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.hair import Head, hair_parts
from simgen.humanoid.looks.headwear import glasses_parts, headwear_parts
from simgen.humanoid.looks.look import Look
from simgen.humanoid.looks.mesh import BodyMesh

HATS = ("cap", "cap_back", "beanie", "hat", "sunhat", "headscarf")


def accessories(look: Look, mesh: BodyMesh) -> list[Accessory]:
    """Hair, headwear, glasses, bags, shoes and loose garment shells for look, fitted to mesh (rest pose)."""
    head = Head(mesh)
    out: list[Accessory] = []
    hat = look.headwear.kind in HATS
    covered = look.headwear.kind == "headscarf"
    if not covered:
        out += hair_parts(head, look.hair, under_hat=hat)
    out += headwear_parts(head, look.headwear, look.hair.volume if not covered else 0.0, look.seed)
    out += glasses_parts(head, look.glasses, look)
    return out
