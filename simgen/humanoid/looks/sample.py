"""``sample_look``: a plausible everyday appearance drawn from a seed (and, when known, the body's age and sex).

The draw is a small generative story: who (age group, femininity), their skin, face and hair, a season
(warm / mild / cold, which sets sleeves, layers, legwear, headwear), then each garment from kind-specific
probabilities and palettes. Children get brighter colours, prints, sneakers and school backpacks; elderly
people muted colours, cardigans, coats, flat shoes, glasses and hats more often.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from simgen.humanoid.looks import palettes as pal
from simgen.humanoid.looks.look import (
    Bag,
    Bottom,
    Fabric,
    Face,
    Hair,
    Headwear,
    Look,
    Shoes,
    Skin,
    Socks,
    Top,
)

RGB = tuple[float, float, float]


def age_group_of(age_years: float) -> str:
    return "child" if age_years < 13 else "teen" if age_years < 20 else "adult" if age_years < 65 else "elderly"


def _pick(rng: np.random.Generator, table: dict[str, float]) -> str:
    keys = list(table)
    w = np.array([table[k] for k in keys], dtype=float)
    return keys[int(rng.choice(len(keys), p=w / w.sum()))]


def _r(x: float) -> float:
    return round(float(x), 4)


def sample_look(seed: int, *, age_years: float | None = None, femininity: float | None = None) -> Look:
    """A Look drawn from seed alone (deterministic). age_years and femininity (0 male .. 1 female, e.g. Anny's
    gender phenotype) make it fit a given body; left None they are drawn too."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, 0x100C5]))
    if age_years is None:
        age_years = float(rng.choice([rng.uniform(4, 13), rng.uniform(13, 20), rng.uniform(20, 65),
                                      rng.uniform(65, 90)], p=[0.12, 0.1, 0.6, 0.18]))
    if femininity is None:
        femininity = float(rng.choice([rng.uniform(0, 0.25), rng.uniform(0.75, 1.0), rng.uniform(0.25, 0.75)],
                                      p=[0.45, 0.45, 0.1]))
    group = age_group_of(age_years)
    fem = float(np.clip(femininity, 0, 1))
    female = rng.random() < fem  # styling follows the body's sex mostly, not always
    season = _pick(rng, {"warm": 0.35, "mild": 0.4, "cold": 0.25})
    bright = {"child": 3.0, "teen": 1.4, "adult": 1.0, "elderly": 0.5}[group]

    pigment, skin_rgb = pal.skin_tone(rng)
    skin = Skin(rgb=skin_rgb, redness=_r(rng.uniform(0.15, 0.5) * (1.2 - 0.6 * pigment)),
                freckles=_r(rng.uniform(0.2, 0.8) if pigment < 0.25 and rng.random() < 0.25 else 0.0),
                tone_seed=int(rng.integers(1 << 30)),
                nail_rgb=pal.cloth_colour(rng, ("red", "burgundy", "pink", "coral", "black", "lavender"))
                if female and group != "child" and rng.random() < 0.3 else None)
    hair_name, hair_rgb = pal.hair_colour(rng, pigment, group)
    hair = _hair(rng, group, female, pigment, hair_rgb)
    brow_rgb = hair_rgb if hair_name not in ("grey", "silver", "white") or rng.random() < 0.5 else \
        pal.jitter((0.25, 0.22, 0.2), rng, 0.02, 0.1, 0.1)
    if hair_name.startswith("dyed"):
        brow_rgb = pal.jitter(pal.HAIR["dark_brown"], rng, 0.02, 0.05, 0.1)
    if hair_name in ("blonde", "platinum"):
        brow_rgb = tuple(float(c) * 0.7 for c in brow_rgb)  # brows are darker than blonde hair
    lip = np.asarray(skin_rgb) * np.array([0.92, 0.68, 0.68]) + np.array([0.06, 0.0, 0.0])
    if female and group in ("teen", "adult", "elderly") and rng.random() < 0.35:
        lip = np.asarray(pal.cloth_colour(rng, ("red", "burgundy", "pink", "coral", "maroon", "hot_pink")))
    beard = "none"
    if not female and group in ("adult", "elderly") and fem < 0.5:
        beard = _pick(rng, {"none": 0.55, "stubble": 0.2, "moustache": 0.05, "goatee": 0.06, "full": 0.14})
    face = Face(iris_rgb=pal.iris_colour(rng, pigment), brow_rgb=tuple(_r(c) for c in brow_rgb),
                brow_weight=_r(rng.uniform(0.5, 1.0) if not female else rng.uniform(0.35, 0.8)),
                lip_rgb=pal._rgb(lip), beard=beard,
                eyeliner=_r(rng.uniform(0.3, 1.0) if female and group != "child" and rng.random() < 0.3 else 0.0))

    top, outer = _tops(rng, group, female, season, bright)
    top = _off_skin(rng, top, skin_rgb)
    outer = _off_skin(rng, outer, skin_rgb) if outer is not None else None
    bottom = _off_skin(rng, _bottom(rng, group, female, season, bright, top), skin_rgb)
    shoes, socks = _feet(rng, group, female, season, bright, bottom)
    headwear = _headwear(rng, group, female, season, hair)
    glasses = _pick(rng, {"none": 0.8 if group != "elderly" else 0.4, "glasses": 0.12 if group != "elderly" else 0.55,
                          "sunglasses": 0.08 if season == "warm" and group != "child" else 0.01})
    bag = _bag(rng, group, female)
    return Look(seed=int(seed), age_group=group, femininity=_r(fem), skin=skin, face=face, hair=hair, top=top,
                outer=outer, bottom=bottom, shoes=shoes, socks=socks, headwear=headwear, glasses=glasses, bag=bag)


def _off_skin(rng, garment, skin: RGB):
    """Re-colour a garment whose colour is close to the skin tone (it would read as bare skin)."""
    fab = garment.fabric
    for _ in range(6):
        if np.linalg.norm(np.subtract(fab.rgb, skin)) >= 0.16:
            break
        fab = dataclasses.replace(fab, rgb=pal.cloth_colour(rng))
    return dataclasses.replace(garment, fabric=fab)


def _hair(rng, group: str, female: bool, pigment: float, rgb: RGB) -> Hair:
    if female:
        table = {"long": 0.26, "ponytail": 0.16, "bob": 0.14, "bun": 0.1, "curly": 0.08, "short": 0.07,
                 "side_part": 0.03, "braids": 0.05, "afro": 0.04 if pigment > 0.55 else 0.005,
                 "crop": 0.04, "buzz": 0.01}
        if group == "elderly":
            table.update(short=0.3, bob=0.25, crop=0.15, long=0.05, ponytail=0.03, braids=0.01)
    else:
        table = {"short": 0.34, "crop": 0.16, "side_part": 0.14, "buzz": 0.1, "bald": 0.04, "curly": 0.06,
                 "afro": 0.05 if pigment > 0.55 else 0.005, "long": 0.03, "ponytail": 0.02, "bun": 0.01,
                 "braids": 0.02 if pigment > 0.55 else 0.0}
        if group == "elderly":
            table.update(bald=0.3, buzz=0.12, short=0.3, side_part=0.2, long=0.005)
        if group == "child":
            table.update(bald=0.0, buzz=0.05)
    style = _pick(rng, table)
    length = {"long": rng.uniform(0.12, 0.35), "ponytail": rng.uniform(0.12, 0.3), "braids": rng.uniform(0.15, 0.35),
              "bob": rng.uniform(0.02, 0.07)}.get(style, 0.0)
    volume = {"bald": 0.0, "buzz": 0.002, "short": rng.uniform(0.008, 0.018), "crop": rng.uniform(0.006, 0.012),
              "side_part": rng.uniform(0.01, 0.02), "curly": rng.uniform(0.025, 0.045),
              "afro": rng.uniform(0.045, 0.075)}.get(style, rng.uniform(0.008, 0.016))
    fringe = style in ("long", "bob", "short", "crop") and rng.random() < (0.35 if female else 0.15)
    return Hair(style=style, rgb=rgb, length=_r(length), volume=_r(volume), fringe=bool(fringe),
                seed=int(rng.integers(1 << 30)))


def _fabric(rng, rgb: RGB, table: dict[str, float], weave: str, bright: float, scale=(0.015, 0.06)) -> Fabric:
    pattern = _pick(rng, table)
    rgb2 = pal.contrast(rgb, rng) if pattern not in ("heather", "plain") else pal.jitter(rgb, rng, 0.0, 0.1, 0.15)
    if pattern in ("plaid", "checks", "floral", "camo") and rng.random() < 0.6:
        rgb2 = pal.cloth_colour(rng, bright=bright * 1.5)
    if pattern == "camo":
        rgb, rgb2 = pal.cloth_colour(rng, ("olive", "khaki", "brown", "dark_green", "tan")), \
            pal.cloth_colour(rng, ("olive", "khaki", "brown", "dark_green", "black", "beige"))
    return Fabric(rgb=rgb, pattern=pattern, rgb2=rgb2, scale=_r(rng.uniform(*scale)), weave=weave,
                  seed=int(rng.integers(1 << 30)))


_PRINT_TABLE = {"none": 0.45, "logo": 0.15, "text": 0.15, "graphic": 0.12, "band": 0.05, "stripe_chest": 0.05,
                "number": 0.03}


def _tops(rng, group: str, female: bool, season: str, bright: float) -> tuple[Top, Top | None]:
    kinds = {"tshirt": 0.3, "longsleeve": 0.08, "tank": 0.04, "shirt": 0.14, "polo": 0.06, "blouse": 0.0,
             "sweater": 0.12, "hoodie": 0.1, "dress": 0.0}
    if female:
        kinds.update(blouse=0.1, dress=0.12 if group != "child" else 0.14, tank=0.06, polo=0.03)
    if group == "child":
        kinds.update(shirt=0.04, polo=0.04, blouse=0.02, tshirt=0.45, hoodie=0.16)
    if group == "elderly":
        kinds.update(sweater=0.25, shirt=0.25, tank=0.0, hoodie=0.03, tshirt=0.12, blouse=0.12 if female else 0)
    if season == "warm":
        kinds.update(tshirt=kinds["tshirt"] * 1.6, tank=kinds["tank"] * 2.5, sweater=kinds["sweater"] * 0.2,
                     hoodie=kinds["hoodie"] * 0.2, dress=kinds["dress"] * 1.5)
    if season == "cold":
        kinds.update(tank=0.0, tshirt=kinds["tshirt"] * 0.5, sweater=kinds["sweater"] * 1.8,
                     hoodie=kinds["hoodie"] * 1.4)
    kind = _pick(rng, kinds)
    top = _top(rng, kind, group, female, season, bright)
    top = dataclasses.replace(top, open_front=False)  # nothing under the inner layer but skin
    outer = None
    p_outer = {"warm": 0.06, "mild": 0.4, "cold": 0.85}[season]
    if kind not in ("tank",) and rng.random() < p_outer:
        okinds = {"jacket": 0.35, "blazer": 0.12 if group in ("adult", "elderly") else 0.0,
                  "coat": 0.25 if season == "cold" else 0.08, "puffer": 0.2 if season == "cold" else 0.04,
                  "hoodie": 0.12 if kind not in ("hoodie",) and group != "elderly" else 0.0,
                  "sweater": 0.1 if kind in ("shirt", "blouse", "polo") else 0.0}
        outer = _top(rng, _pick(rng, okinds), group, female, season, bright, outer=True)
    return top, outer


def _top(rng, kind: str, group: str, female: bool, season: str, bright: float, outer: bool = False) -> Top:
    plain_heavy = {"plain": 0.55, "heather": 0.15, "stripes": 0.1, "colorblock": 0.04, "dots": 0.02,
                   "camo": 0.01, "floral": 0.01}
    if kind in ("tshirt", "longsleeve", "tank"):
        colour = pal.cloth_colour(rng, bright=bright * 1.3)
        fab = _fabric(rng, colour, plain_heavy, "knit", bright)
        sleeve = {"tshirt": rng.uniform(0.2, 0.34), "longsleeve": rng.uniform(0.92, 1.0), "tank": 0.0}[kind]
        neck = _pick(rng, {"crew": 0.7, "v": 0.2, "scoop": 0.1 if female else 0.02})
        return Top(kind=kind, fabric=fab, sleeve=_r(sleeve), hem=_r(rng.uniform(-0.03, 0.06)), neckline=neck,
                   print=_pick(rng, _PRINT_TABLE | ({"graphic": 0.3, "text": 0.2} if group == "child" else {})),
                   print_rgb=pal.contrast(colour, rng), print_seed=int(rng.integers(1 << 30)),
                   trim_rgb=colour, tucked=False)
    if kind in ("shirt", "blouse", "polo"):
        colour = pal.cloth_colour(rng, ("white", "light_blue", "sky", "light_grey", "navy", "black", "pink", "cream",
                                        "dark_blue", "olive", "burgundy", "khaki", "sage", "lavender", "grey", "mint",
                                        "red", "charcoal"), bright=bright)
        pats = {"plain": 0.45, "pinstripes": 0.12, "stripes": 0.1, "checks": 0.12, "plaid": 0.13, "dots": 0.03,
                "floral": 0.05 if female or kind == "shirt" else 0.0}
        if kind == "polo":
            pats = {"plain": 0.75, "stripes": 0.15, "heather": 0.1}
        fab = _fabric(rng, colour, pats, "cotton" if kind != "polo" else "knit", bright, scale=(0.012, 0.05))
        sleeve = rng.uniform(0.9, 1.0) if rng.random() < (0.65 if season != "warm" else 0.3) else rng.uniform(0.2,
                                                                                                          0.35)
        if kind == "polo":
            sleeve = rng.uniform(0.2, 0.32)
        if sleeve > 0.5 and rng.random() < 0.3:
            sleeve = rng.uniform(0.55, 0.75)  # rolled up
        neck = {"shirt": "collar", "polo": "polo", "blouse": _pick(rng, {"collar": 0.4, "v": 0.3, "scoop": 0.3})}[kind]
        return Top(kind=kind, fabric=fab, sleeve=_r(sleeve), hem=_r(rng.uniform(0.0, 0.09)), neckline=neck,
                   closure="buttons" if kind != "polo" or rng.random() < 0.5 else "placket",
                   trim_rgb=pal.jitter((0.9, 0.9, 0.88) if rng.random() < 0.5 else colour, rng, 0.01, 0.05, 0.05),
                   pockets=kind == "shirt" and rng.random() < 0.5,
                   tucked=kind != "polo" and group in ("adult", "elderly") and rng.random() < 0.35)
    if kind == "sweater":
        colour = pal.cloth_colour(rng, bright=bright * 0.8)
        fab = _fabric(rng, colour, {"plain": 0.6, "heather": 0.2, "stripes": 0.12, "colorblock": 0.04,
                                    "checks": 0.04}, "wool", bright, scale=(0.03, 0.08))
        cardigan = group == "elderly" and rng.random() < 0.5 or rng.random() < 0.15
        return Top(kind=kind, fabric=fab, sleeve=_r(rng.uniform(0.9, 1.0)), hem=_r(rng.uniform(-0.02, 0.06)),
                   neckline=_pick(rng, {"crew": 0.55, "v": 0.3, "turtle": 0.15}) if not cardigan else "v",
                   closure="buttons" if cardigan else "none", open_front=cardigan and rng.random() < 0.5,
                   trim_rgb=colour)
    if kind == "hoodie":
        colour = pal.cloth_colour(rng, bright=bright * 1.2)
        fab = _fabric(rng, colour, {"plain": 0.75, "heather": 0.2, "colorblock": 0.05}, "knit", bright)
        zip_ = rng.random() < 0.35
        return Top(kind=kind, fabric=fab, sleeve=_r(rng.uniform(0.93, 1.0)), hem=_r(rng.uniform(0.0, 0.08)),
                   neckline="hood", closure="zipper" if zip_ else "none", open_front=zip_ and rng.random() < 0.4,
                   print=_pick(rng, {"none": 0.5, "text": 0.25, "logo": 0.2, "graphic": 0.05}) if not zip_ else "none",
                   print_rgb=pal.contrast(colour, rng), print_seed=int(rng.integers(1 << 30)),
                   trim_rgb=pal.jitter(colour, rng, 0.0, 0.05, 0.1), pockets=True)
    if kind == "dress":
        colour = pal.cloth_colour(rng, bright=bright * 1.5)
        fab = _fabric(rng, colour, {"plain": 0.5, "floral": 0.2, "dots": 0.1, "stripes": 0.1, "checks": 0.05,
                                    "colorblock": 0.05}, "cotton", bright)
        sleeve = float(rng.choice([0.0, rng.uniform(0.12, 0.3), rng.uniform(0.85, 1.0)], p=[0.35, 0.4, 0.25]))
        if season == "cold":
            sleeve = rng.uniform(0.85, 1.0)
        return Top(kind=kind, fabric=fab, sleeve=_r(sleeve), hem=_r(rng.uniform(0.3, 0.85)),
                   neckline=_pick(rng, {"scoop": 0.35, "v": 0.3, "crew": 0.25, "collar": 0.1}), trim_rgb=colour)
    # outerwear
    if kind in ("jacket", "puffer"):
        colour = pal.cloth_colour(rng, pal.OUTERWEAR, bright=bright)
        weave = _pick(rng, {"synthetic": 0.5, "denim": 0.2, "leather": 0.15, "cotton": 0.15}) if kind == "jacket" \
            else "synthetic"
        if weave == "denim":
            colour = pal.denim_colour(rng)
        if weave == "leather":
            colour = pal.cloth_colour(rng, ("black", "brown", "tan", "burgundy", "charcoal"))
        fab = _fabric(rng, colour, {"plain": 0.85, "colorblock": 0.1, "camo": 0.05}, weave, bright)
        return Top(kind=kind, fabric=fab, sleeve=_r(rng.uniform(0.95, 1.05)), hem=_r(rng.uniform(-0.03, 0.06)),
                   neckline=_pick(rng, {"high": 0.4, "collar": 0.4, "hood": 0.2}) if kind == "jacket" else "high",
                   closure="zipper" if weave != "denim" else "buttons", open_front=rng.random() < 0.55,
                   trim_rgb=pal.jitter(colour, rng, 0.0, 0.05, 0.2), pockets=True)
    if kind == "blazer":
        colour = pal.cloth_colour(rng, ("navy", "charcoal", "black", "grey", "beige", "camel", "brown", "olive",
                                        "burgundy"), bright=bright)
        fab = _fabric(rng, colour, {"plain": 0.7, "pinstripes": 0.12, "checks": 0.08, "heather": 0.1}, "wool",
                      bright, scale=(0.01, 0.03))
        return Top(kind=kind, fabric=fab, sleeve=_r(rng.uniform(0.97, 1.02)), hem=_r(rng.uniform(0.05, 0.14)),
                   neckline="lapel", closure="buttons", open_front=True, trim_rgb=colour, pockets=True)
    colour = pal.cloth_colour(rng, pal.OUTERWEAR, bright=bright)  # coat
    fab = _fabric(rng, colour, {"plain": 0.7, "heather": 0.12, "checks": 0.08, "plaid": 0.1}, "wool", bright,
                  scale=(0.03, 0.1))
    return Top(kind="coat", fabric=fab, sleeve=_r(rng.uniform(0.97, 1.05)), hem=_r(rng.uniform(0.3, 0.75)),
               neckline=_pick(rng, {"lapel": 0.6, "collar": 0.25, "high": 0.15}), closure="buttons",
               open_front=rng.random() < 0.45, trim_rgb=colour, pockets=True)


def _bottom(rng, group: str, female: bool, season: str, bright: float, top: Top) -> Bottom:
    if top.kind == "dress":
        fab = Fabric(rgb=top.fabric.rgb)
        return Bottom(kind="none", fabric=fab, length=0.0)
    kinds = {"jeans": 0.36, "trousers": 0.22, "chinos": 0.12, "joggers": 0.08, "shorts": 0.1,
             "skirt": 0.12 if female else 0.0, "leggings": 0.06 if female else 0.0}
    if season == "warm":
        kinds.update(shorts=0.35, skirt=kinds["skirt"] * 1.5)
    if season == "cold":
        kinds.update(shorts=0.01)
    if group == "elderly":
        kinds.update(jeans=0.15, trousers=0.45, joggers=0.04, shorts=kinds["shorts"] * 0.4, leggings=0.01)
    if group == "child":
        kinds.update(joggers=0.18, shorts=kinds["shorts"] * 1.5, trousers=0.08, chinos=0.04)
    kind = _pick(rng, kinds)
    belt = None
    if kind == "jeans":
        fab = _fabric(rng, pal.denim_colour(rng), {"plain": 1.0}, "denim", bright)
        length = rng.uniform(0.95, 1.02) if rng.random() < 0.85 else rng.uniform(0.85, 0.95)
        belt = pal.cloth_colour(rng, ("black", "brown", "tan")) if rng.random() < 0.4 else None
    elif kind in ("trousers", "chinos"):
        names = pal.TROUSER if kind == "trousers" else ("khaki", "beige", "navy", "olive", "tan", "grey", "cream",
                                                          "brown", "black", "burgundy", "sage")
        fab = _fabric(rng, pal.cloth_colour(rng, names), {"plain": 0.8, "pinstripes": 0.05, "checks": 0.05,
                                                           "heather": 0.1}, "wool" if kind == "trousers" else "cotton",
                      bright, scale=(0.008, 0.03))
        length = rng.uniform(0.96, 1.03)
        belt = pal.cloth_colour(rng, ("black", "brown", "tan")) if rng.random() < 0.5 else None
    elif kind == "joggers":
        fab = _fabric(rng, pal.cloth_colour(rng, ("black", "charcoal", "grey", "navy", "light_grey", "olive", "red",
                                                  "royal_blue", "burgundy")), {"plain": 0.7, "heather": 0.3}, "knit",
                      bright)
        length = rng.uniform(0.94, 1.0)
    elif kind == "shorts":
        if rng.random() < 0.35:
            fab = _fabric(rng, pal.denim_colour(rng), {"plain": 1.0}, "denim", bright)
        else:
            fab = _fabric(rng, pal.cloth_colour(rng, bright=bright), {"plain": 0.7, "checks": 0.08, "plaid": 0.07,
                                                                       "camo": 0.05, "heather": 0.1}, "cotton", bright)
        length = rng.uniform(0.2, 0.5)
    elif kind == "skirt":
        fab = _fabric(rng, pal.cloth_colour(rng, bright=bright * 1.3), {"plain": 0.55, "plaid": 0.12, "floral": 0.13,
                                                                         "dots": 0.05, "pinstripes": 0.05,
                                                                         "heather": 0.1}, "cotton", bright)
        if rng.random() < 0.2:
            fab = _fabric(rng, pal.denim_colour(rng), {"plain": 1.0}, "denim", bright)
        length = float(rng.choice([rng.uniform(0.2, 0.4), rng.uniform(0.4, 0.6), rng.uniform(0.6, 0.9)],
                                  p=[0.35, 0.4, 0.25]))
    else:  # leggings
        fab = _fabric(rng, pal.cloth_colour(rng, ("black", "charcoal", "navy", "grey", "burgundy", "olive")),
                      {"plain": 0.85, "heather": 0.1, "floral": 0.05}, "synthetic", bright)
        length = rng.uniform(0.88, 1.0)
    return Bottom(kind=kind, fabric=fab, length=_r(length), rise=_r(rng.uniform(0.03, 0.12)), belt_rgb=belt)


def _feet(rng, group: str, female: bool, season: str, bright: float, bottom: Bottom) -> tuple[Shoes, Socks]:
    kinds = {"sneakers": 0.38, "runners": 0.14, "boots": 0.12, "dress": 0.12, "flats": 0.06 if female else 0.0,
             "sandals": 0.06, "heels": 0.05 if female else 0.0}
    if season == "cold":
        kinds.update(boots=0.35, sandals=0.0)
    if season == "warm":
        kinds.update(sandals=0.22, boots=0.03)
    if group == "child":
        kinds.update(dress=0.01, heels=0.0, runners=0.25)
    if group == "elderly":
        kinds.update(dress=0.3, runners=0.08, heels=0.0, flats=0.12 if female else 0.0)
    kind = _pick(rng, kinds)
    white_sole = kind in ("sneakers", "runners") and rng.random() < 0.7
    if kind in ("sneakers", "runners"):
        rgb = pal.cloth_colour(rng, ("white", "black", "grey", "navy", "light_grey", "red", "royal_blue", "cream",
                                     "pink", "green", "burgundy", "beige"), bright=bright * 1.5)
        shaft = 0.0
    elif kind == "boots":
        rgb = pal.cloth_colour(rng, ("black", "brown", "tan", "charcoal", "camel", "burgundy", "olive"))
        shaft = float(rng.uniform(0.04, 0.14) if rng.random() < 0.7 else rng.uniform(0.18, 0.32))
    else:
        rgb = pal.cloth_colour(rng, ("black", "brown", "tan", "burgundy", "beige", "navy", "red", "charcoal"))
        shaft = 0.0
    sole = (pal.jitter((0.92, 0.91, 0.88), rng, 0.01, 0.05, 0.02) if white_sole
            else pal.jitter((0.08, 0.07, 0.07) if rng.random() < 0.7 else (0.45, 0.33, 0.2), rng, 0.02, 0.1, 0.1))
    shoes = Shoes(kind=kind, rgb=rgb, sole_rgb=sole, accent_rgb=pal.contrast(rgb, rng), shaft=_r(shaft))
    if kind in ("sandals", "heels", "flats"):
        socks = Socks("tights" if female and season == "cold" and bottom.kind in ("skirt", "none") else "none",
                      pal.cloth_colour(rng, ("black", "charcoal", "navy", "beige")))
    else:
        length = _pick(rng, {"ankle": 0.45, "crew": 0.45, "knee": 0.1 if group == "child" or female else 0.02})
        if female and bottom.kind in ("skirt", "none") and season != "warm" and rng.random() < 0.6:
            length = "tights"
        socks = Socks(length, pal.cloth_colour(rng, ("white", "black", "grey", "navy", "light_grey", "red",
                                                      "burgundy", "beige"), bright=bright))
    return shoes, socks


def _headwear(rng, group: str, female: bool, season: str, hair: Hair) -> Headwear:
    table = {"none": 0.8, "cap": 0.07, "cap_back": 0.01, "beanie": 0.03, "hat": 0.02, "sunhat": 0.0,
             "headscarf": 0.015 if female and group != "child" else 0.0}
    if season == "cold":
        table.update(beanie=0.18, hat=0.04)
    if season == "warm":
        table.update(cap=0.14, sunhat=0.04 if female or group == "elderly" else 0.01, hat=0.03)
    if group == "elderly":
        table.update(hat=table["hat"] * 3)
    if hair.style in ("bun", "afro"):
        table.update(cap=table["cap"] * 0.3, beanie=table["beanie"] * 0.5)
    kind = _pick(rng, table)
    rgb = pal.cloth_colour(rng, bright=1.5)
    if kind in ("hat", "sunhat"):
        rgb = pal.cloth_colour(rng, ("black", "charcoal", "brown", "beige", "camel", "navy", "cream", "khaki"))
    return Headwear(kind=kind, rgb=rgb, rgb2=pal.contrast(rgb, rng))


def _bag(rng, group: str, female: bool) -> Bag:
    table = {"none": 0.6, "backpack": 0.2, "shoulder_bag": 0.1, "handbag": 0.07 if female else 0.0,
             "tote": 0.04 if female else 0.01}
    if group == "child":
        table.update(backpack=0.45, shoulder_bag=0.02, handbag=0.0, tote=0.0)
    if group == "teen":
        table.update(backpack=0.4)
    kind = _pick(rng, table)
    rgb = pal.cloth_colour(rng, bright=1.5 if group == "child" else 0.8)
    if kind == "handbag":
        rgb = pal.cloth_colour(rng, ("black", "brown", "tan", "burgundy", "beige", "camel", "red", "cream"))
    return Bag(kind=kind, rgb=rgb, rgb2=pal.jitter(rgb, rng, 0.0, 0.1, 0.3), side=str(rng.choice(["left", "right"])))
