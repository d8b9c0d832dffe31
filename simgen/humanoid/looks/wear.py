"""``accessories(look, mesh)``: every extra mesh a look puts on a body, fitted to that body."""

from __future__ import annotations

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.bags import bag_parts
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.looks.hair import Head, hair_parts
from simgen.humanoid.looks.headwear import glasses_parts, headwear_parts
from simgen.humanoid.looks.look import Look
from simgen.humanoid.looks.shells import collar_shell, hood_shell, skirt_shell, trouser_legs
from simgen.humanoid.looks.shoes import shoe_parts

HATS = ("cap", "cap_back", "beanie", "hat", "sunhat", "headscarf")
SKIRT_FLARE = {"skirt": 0.22, "dress": 0.28, "coat": 0.12}


def accessories(look: Look, mesh: BodyMesh) -> list[Accessory]:
    """Hair, headwear, glasses, collars and hoods, skirt and coat shells, shoes and bags for look, fitted to mesh
    (rest pose). Deterministic for (look, mesh)."""
    head = Head(mesh)
    out: list[Accessory] = []
    hat = look.headwear.kind in HATS
    covered = look.headwear.kind == "headscarf"
    if not covered:
        out += hair_parts(head, look.hair, under_hat=hat)
    out += headwear_parts(head, look.headwear, look.hair.volume if not covered else 0.0, look.seed)
    out += glasses_parts(head, look.glasses, look)
    out += _garment_parts(look, mesh)
    out += shoe_parts(mesh, look.shoes, look.seed)
    out += bag_parts(mesh, look.bag)
    return out


def _garment_parts(look: Look, mesh: BodyMesh) -> list[Accessory]:
    lm = mesh.landmarks
    s = mesh.height / 1.75
    zh = 0.5 * float(lm["left_hip"][2] + lm["right_hip"][2])
    za = 0.5 * float(lm["left_ankle"][2] + lm["right_ankle"][2])
    out: list[Accessory] = []
    outer = look.outer
    top = look.top
    # Collars: the outermost layer's shows; a shirt collar shows above a sweater or an open jacket too.
    if outer is not None and outer.neckline == "collar":
        out.append(collar_shell(mesh, outer, big=True))
    elif top.neckline in ("collar", "polo") and (outer is None or outer.open_front or outer.neckline in ("v",
                                                                                                         "lapel")):
        out.append(collar_shell(mesh, top))
    hooded = outer if outer is not None and outer.neckline == "hood" else top if top.neckline == "hood" else None
    if hooded is not None:
        out.append(hood_shell(mesh, hooded))
    out += trouser_legs(mesh, look.bottom)
    if look.bottom.kind == "skirt":
        z_top = zh + look.bottom.rise * s
        z_bot = zh - look.bottom.length * (zh - za)
        sh = skirt_shell(mesh, look.bottom.fabric, z_top, z_bot, SKIRT_FLARE["skirt"], "skirt")
        if sh is not None:
            out.append(sh)
    for garment in (top, outer):
        if garment is not None and garment.kind in ("dress", "coat") and garment.hem > 0.25:
            z_bot = zh - garment.hem * (zh - za)
            sh = skirt_shell(mesh, garment.fabric, zh + 0.03 * s, z_bot, SKIRT_FLARE[garment.kind],
                             f"{garment.kind}_skirt", ease=0.012 if garment.kind == "coat" else 0.008)
            if sh is not None:
                out.append(sh)
    return out
