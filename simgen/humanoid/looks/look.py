"""``Look``: everything that dresses one body, as plain frozen data (JSON-able with ``look_to_dict``).

Colours are sRGB triples in [0, 1]. Lengths along a limb are fractions of the limb (0 = its top joint, 0.5 the
knee or elbow, 1 the ankle or wrist); hem heights of tops are fractions of the leg below the hip joints
(negative: above them). The kinds each field takes are the tuples below; painting and the accessories read them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

RGB = tuple[float, float, float]

FABRIC_PATTERNS = ("plain", "heather", "stripes", "pinstripes", "checks", "plaid", "dots", "floral", "camo",
                   "colorblock")
WEAVES = ("cotton", "knit", "denim", "wool", "leather", "synthetic", "linen")
TOP_KINDS = ("tshirt", "longsleeve", "tank", "shirt", "polo", "blouse", "sweater", "hoodie", "jacket", "blazer",
             "coat", "puffer", "dress")
NECKLINES = ("crew", "v", "scoop", "collar", "polo", "hood", "turtle", "lapel", "high")
CLOSURES = ("none", "buttons", "zipper", "placket")
PRINTS = ("none", "logo", "text", "graphic", "band", "stripe_chest", "number")
BOTTOM_KINDS = ("trousers", "jeans", "chinos", "joggers", "shorts", "skirt", "leggings", "none")
SHOE_KINDS = ("sneakers", "runners", "boots", "dress", "flats", "sandals", "heels")
SOCK_LENGTHS = ("none", "ankle", "crew", "knee", "tights")
HAIR_STYLES = ("bald", "buzz", "short", "crop", "side_part", "bob", "long", "ponytail", "bun", "curly", "afro",
               "braids")
HEADWEAR = ("none", "cap", "cap_back", "beanie", "hat", "sunhat", "headscarf")
BEARDS = ("none", "stubble", "moustache", "goatee", "full")
GLASSES = ("none", "glasses", "sunglasses")
BAGS = ("none", "backpack", "shoulder_bag", "handbag", "tote")
AGE_GROUPS = ("child", "teen", "adult", "elderly")


@dataclass(frozen=True)
class Fabric:
    """A cloth: base colour, pattern (FABRIC_PATTERNS) in a second colour, pattern period (m), weave (WEAVES)."""

    rgb: RGB
    pattern: str = "plain"
    rgb2: RGB = (1.0, 1.0, 1.0)
    scale: float = 0.03
    weave: str = "cotton"
    seed: int = 0


@dataclass(frozen=True)
class Top:
    """An upper-body garment (TOP_KINDS). sleeve: 0 none .. 1 to the wrist; hem: below the hip joints as a share
    of the leg (dresses and coats reach down the thighs); a dress or coat with hem > 0.25 also gets a loose shell."""

    kind: str
    fabric: Fabric
    sleeve: float
    hem: float
    neckline: str
    closure: str = "none"
    open_front: bool = False
    print: str = "none"
    print_rgb: RGB = (1.0, 1.0, 1.0)
    print_seed: int = 0
    trim_rgb: RGB = (0.1, 0.1, 0.1)
    pockets: bool = False
    tucked: bool = False


@dataclass(frozen=True)
class Bottom:
    """Legwear (BOTTOM_KINDS): length along the leg (0 hip .. 1 ankle), waist rise (m above the hip joints)."""

    kind: str
    fabric: Fabric
    length: float
    rise: float = 0.06
    belt_rgb: RGB | None = None


@dataclass(frozen=True)
class Shoes:
    """Footwear (SHOE_KINDS): upper, sole and accent colours; shaft: boot height above the ankle (m)."""

    kind: str
    rgb: RGB
    sole_rgb: RGB
    accent_rgb: RGB
    shaft: float = 0.0


@dataclass(frozen=True)
class Socks:
    length: str = "ankle"
    rgb: RGB = (0.9, 0.9, 0.9)


@dataclass(frozen=True)
class Skin:
    """Skin colour and its variation: redness (cheeks, lips, knuckles), freckles, blush; nail colour."""

    rgb: RGB
    redness: float = 0.3
    freckles: float = 0.0
    tone_seed: int = 0
    nail_rgb: RGB | None = None


@dataclass(frozen=True)
class Face:
    iris_rgb: RGB
    brow_rgb: RGB
    brow_weight: float
    lip_rgb: RGB
    beard: str = "none"
    eyeliner: float = 0.0


@dataclass(frozen=True)
class Hair:
    """Hair (HAIR_STYLES): colour, length (m below the ears for long styles), volume (m above the scalp), fringe."""

    style: str
    rgb: RGB
    length: float = 0.0
    volume: float = 0.012
    fringe: bool = False
    seed: int = 0


@dataclass(frozen=True)
class Headwear:
    kind: str = "none"
    rgb: RGB = (0.1, 0.1, 0.1)
    rgb2: RGB = (0.9, 0.9, 0.9)


@dataclass(frozen=True)
class Bag:
    kind: str = "none"
    rgb: RGB = (0.1, 0.1, 0.1)
    rgb2: RGB = (0.3, 0.3, 0.3)
    side: str = "left"


@dataclass(frozen=True)
class Look:
    """A whole appearance: who (age group, femininity 0..1), skin, face, hair, clothes and accessories."""

    seed: int
    age_group: str
    femininity: float
    skin: Skin
    face: Face
    hair: Hair
    top: Top
    outer: Top | None
    bottom: Bottom
    shoes: Shoes
    socks: Socks
    headwear: Headwear
    glasses: str
    bag: Bag


def look_to_dict(look: Look) -> dict[str, Any]:
    """A JSON-able dict (tuples become lists in json) that ``look_from_dict`` turns back into the same Look."""
    return dataclasses.asdict(look)


_NESTED: dict[str, type] = {"skin": Skin, "face": Face, "hair": Hair, "top": Top, "outer": Top, "bottom": Bottom,
                            "shoes": Shoes, "socks": Socks, "headwear": Headwear, "bag": Bag}


def _tuples(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _build(cls: type, data: dict[str, Any], where: str) -> Any:
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - names
    if unknown:
        raise ValueError(f"{where}: unknown key {sorted(unknown)[0]!r}")
    kw = {}
    for k, v in data.items():
        if k == "fabric":
            v = _build(Fabric, v, f"{where}.fabric")
        kw[k] = _tuples(v)
    try:
        return cls(**kw)
    except TypeError as e:
        raise ValueError(f"{where}: {e}") from None


def look_from_dict(data: dict[str, Any]) -> Look:
    """Inverse of look_to_dict; a bad key raises ValueError naming it."""
    kw = dict(data)
    for k, cls in _NESTED.items():
        if kw.get(k) is not None:
            kw[k] = _build(cls, kw[k], f"look.{k}")
    return _build(Look, kw, "look")
