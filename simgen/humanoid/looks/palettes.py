"""Colour palettes of real-world skin, hair, eyes and clothing (sRGB in [0, 1]) and how to draw from them.

Skin follows one pigmentation axis (light to deep) with a warm/cool undertone; hair and iris colours are drawn
conditioned on it (dark hair and brown eyes dominate at deep tones, blondes, reds, blue and green eyes occur at
light ones). Clothing palettes weight muted everyday colours (black, navy, greys, white, denim, khaki, earth
tones) over saturated and pastel ones; every draw is jittered a little in HSV so no two garments are identical.
"""

from __future__ import annotations

import colorsys

import numpy as np

RGB = tuple[float, float, float]

# Pigmentation axis 0 (very light) .. 1 (very deep): anchor colours, interpolated.
_SKIN_ANCHORS = np.array([
    (0.97, 0.87, 0.80), (0.94, 0.80, 0.70), (0.89, 0.71, 0.58), (0.80, 0.60, 0.46), (0.69, 0.49, 0.35),
    (0.56, 0.38, 0.26), (0.42, 0.28, 0.19), (0.30, 0.20, 0.14), (0.22, 0.15, 0.11),
])
# Mixture over the axis (weights, means, sds): light, medium, olive/brown, deep.
_SKIN_MIX = ((0.30, 0.14, 0.07), (0.27, 0.36, 0.08), (0.22, 0.56, 0.08), (0.21, 0.80, 0.09))


def skin_tone(rng: np.random.Generator) -> tuple[float, RGB]:
    """(pigmentation in [0, 1], skin sRGB) from a mixture spanning the human range, with an undertone."""
    w = np.array([m[0] for m in _SKIN_MIX])
    k = rng.choice(len(_SKIN_MIX), p=w / w.sum())
    t = float(np.clip(rng.normal(_SKIN_MIX[k][1], _SKIN_MIX[k][2]), 0.0, 1.0))
    x = t * (len(_SKIN_ANCHORS) - 1)
    i = min(int(x), len(_SKIN_ANCHORS) - 2)
    rgb = _SKIN_ANCHORS[i] * (1 - (x - i)) + _SKIN_ANCHORS[i + 1] * (x - i)
    warm = rng.normal(0.0, 0.025)  # + yellow/olive, - pink
    rgb = rgb + np.array([-0.3 * warm, 0.5 * warm, -0.6 * warm]) + rng.normal(0, 0.008, 3)
    return t, _rgb(rgb)


HAIR = {
    "black": (0.035, 0.03, 0.028), "dark_brown": (0.10, 0.068, 0.048), "brown": (0.22, 0.14, 0.085),
    "light_brown": (0.38, 0.27, 0.17), "dark_blonde": (0.52, 0.40, 0.26), "blonde": (0.74, 0.61, 0.42),
    "platinum": (0.86, 0.80, 0.68), "auburn": (0.36, 0.14, 0.07), "red": (0.58, 0.25, 0.10),
    "grey": (0.50, 0.49, 0.47), "silver": (0.70, 0.69, 0.67), "white": (0.86, 0.85, 0.82),
    "dyed_burgundy": (0.35, 0.07, 0.12), "dyed_blue": (0.12, 0.20, 0.45), "dyed_pink": (0.80, 0.45, 0.58),
}


def hair_colour(rng: np.random.Generator, pigment: float, age_group: str) -> tuple[str, RGB]:
    """A natural hair colour name and sRGB, conditioned on skin pigmentation and age."""
    if age_group == "elderly" and rng.random() < 0.75 or age_group == "adult" and rng.random() < 0.08:
        name = str(rng.choice(["grey", "silver", "white", "grey"]))
    elif rng.random() < 0.025 and age_group in ("teen", "adult"):
        name = str(rng.choice(["dyed_burgundy", "dyed_blue", "dyed_pink"]))
    else:
        if pigment > 0.55:
            names, p = ["black", "dark_brown", "brown"], [0.72, 0.24, 0.04]
        elif pigment > 0.3:
            names, p = ["black", "dark_brown", "brown", "light_brown", "auburn"], [0.38, 0.38, 0.16, 0.06, 0.02]
        else:
            names = ["black", "dark_brown", "brown", "light_brown", "dark_blonde", "blonde", "platinum", "auburn",
                     "red"]
            p = [0.08, 0.22, 0.22, 0.14, 0.12, 0.11, 0.03, 0.03, 0.05]
            if age_group == "child":  # children's hair is lighter
                p = [0.04, 0.12, 0.20, 0.18, 0.18, 0.18, 0.04, 0.02, 0.04]
        name = str(rng.choice(names, p=np.array(p) / np.sum(p)))
    return name, jitter(HAIR[name], rng, 0.02, 0.06, 0.06)


_IRIS = {"dark_brown": (0.17, 0.09, 0.04), "brown": (0.33, 0.19, 0.08), "hazel": (0.45, 0.35, 0.16),
         "green": (0.30, 0.42, 0.25), "blue": (0.30, 0.45, 0.62), "grey": (0.45, 0.50, 0.53)}


def iris_colour(rng: np.random.Generator, pigment: float) -> RGB:
    if pigment > 0.45:
        names, p = ["dark_brown", "brown", "hazel"], [0.75, 0.22, 0.03]
    else:
        names, p = ["dark_brown", "brown", "hazel", "green", "blue", "grey"], [0.25, 0.25, 0.12, 0.1, 0.22, 0.06]
    return jitter(_IRIS[str(rng.choice(names, p=p))], rng, 0.02, 0.08, 0.08)


# Clothing colours: name -> (sRGB, weight). Muted everyday colours dominate.
CLOTH = {
    "black": ((0.05, 0.05, 0.055), 7.0), "charcoal": ((0.17, 0.17, 0.18), 6.0), "grey": ((0.42, 0.42, 0.43), 6.0),
    "light_grey": ((0.68, 0.68, 0.68), 4.0), "white": ((0.90, 0.90, 0.88), 7.0), "cream": ((0.88, 0.84, 0.74), 2.5),
    "navy": ((0.08, 0.11, 0.22), 7.0), "dark_blue": ((0.12, 0.20, 0.38), 3.0), "denim_blue": ((0.25, 0.36, 0.52), 2.0),
    "light_blue": ((0.62, 0.72, 0.84), 2.5), "khaki": ((0.66, 0.60, 0.45), 3.0), "beige": ((0.78, 0.71, 0.60), 3.0),
    "tan": ((0.62, 0.47, 0.32), 2.0), "brown": ((0.32, 0.21, 0.13), 3.0), "camel": ((0.70, 0.54, 0.35), 1.5),
    "olive": ((0.33, 0.34, 0.20), 3.0), "dark_green": ((0.11, 0.24, 0.17), 2.0), "sage": ((0.56, 0.62, 0.52), 1.2),
    "burgundy": ((0.36, 0.08, 0.12), 2.5), "rust": ((0.60, 0.27, 0.14), 1.2), "mustard": ((0.78, 0.60, 0.17), 1.2),
    "red": ((0.72, 0.10, 0.12), 2.0), "royal_blue": ((0.15, 0.27, 0.70), 1.2), "yellow": ((0.95, 0.80, 0.20), 0.8),
    "orange": ((0.92, 0.45, 0.12), 0.7), "pink": ((0.90, 0.55, 0.65), 1.2), "hot_pink": ((0.85, 0.20, 0.50), 0.4),
    "teal": ((0.10, 0.45, 0.48), 1.0), "purple": ((0.38, 0.20, 0.50), 0.8), "green": ((0.20, 0.55, 0.25), 0.8),
    "mint": ((0.66, 0.86, 0.76), 0.6), "lavender": ((0.72, 0.66, 0.84), 0.6), "sky": ((0.50, 0.70, 0.90), 0.8),
    "coral": ((0.95, 0.50, 0.42), 0.6), "maroon": ((0.30, 0.09, 0.09), 1.0),
}
MUTED = ("black", "charcoal", "grey", "light_grey", "white", "cream", "navy", "dark_blue", "khaki", "beige",
         "tan", "brown", "olive", "dark_green", "burgundy", "camel", "maroon", "sage")
BRIGHT = ("red", "royal_blue", "yellow", "orange", "pink", "hot_pink", "teal", "purple", "green", "mint",
          "lavender", "sky", "coral", "light_blue", "mustard", "rust")
TROUSER = ("black", "charcoal", "grey", "navy", "khaki", "beige", "brown", "olive", "light_grey", "dark_blue",
           "tan", "burgundy", "cream")
OUTERWEAR = ("black", "charcoal", "navy", "grey", "camel", "olive", "brown", "burgundy", "beige", "dark_green",
             "tan", "red", "royal_blue", "light_grey", "khaki", "mustard")
DENIM = {"dark_wash": (0.09, 0.13, 0.24), "mid_wash": (0.19, 0.29, 0.45), "light_wash": (0.45, 0.55, 0.68),
         "black_denim": (0.10, 0.10, 0.12), "grey_denim": (0.36, 0.38, 0.42), "white_denim": (0.86, 0.86, 0.84)}
_DENIM_P = (0.32, 0.33, 0.13, 0.12, 0.06, 0.04)


def cloth_colour(rng: np.random.Generator, names: tuple[str, ...] | None = None, bright: float = 1.0) -> RGB:
    """A garment colour: from the given names (default all), weighted; bright scales the saturated ones."""
    names = tuple(CLOTH) if names is None else names
    w = np.array([CLOTH[n][1] * (bright if n in BRIGHT else 1.0) for n in names])
    name = names[int(rng.choice(len(names), p=w / w.sum()))]
    return jitter(CLOTH[name][0], rng, 0.015, 0.08, 0.07)


def denim_colour(rng: np.random.Generator) -> RGB:
    name = list(DENIM)[int(rng.choice(len(DENIM), p=_DENIM_P))]
    return jitter(DENIM[name], rng, 0.01, 0.08, 0.08)


def jitter(rgb: RGB | np.ndarray, rng: np.random.Generator, dh: float, ds: float, dv: float) -> RGB:
    """Perturb hue (absolute), saturation and value (relative) a little."""
    h, s, v = colorsys.rgb_to_hsv(*np.clip(np.asarray(rgb, dtype=float), 0, 1))
    h = (h + rng.normal(0, dh)) % 1.0
    s = s * float(np.exp(rng.normal(0, ds)))
    v = v * float(np.exp(rng.normal(0, dv)))
    return _rgb(colorsys.hsv_to_rgb(h, min(s, 1.0), min(v, 1.0)))


def contrast(rgb: RGB, rng: np.random.Generator) -> RGB:
    """A colour that reads against rgb: white or black or a palette colour of different value."""
    lum = 0.3 * rgb[0] + 0.59 * rgb[1] + 0.11 * rgb[2]
    r = rng.random()
    if r < 0.45:
        return jitter((0.92, 0.92, 0.9), rng, 0.01, 0.05, 0.03) if lum < 0.5 else jitter((0.06, 0.06, 0.07), rng,
                                                                                            0.01, 0.05, 0.05)
    for _ in range(8):
        c = cloth_colour(rng, bright=2.5)
        if abs(0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2] - lum) > 0.2:
            return c
    return (0.9, 0.9, 0.9) if lum < 0.5 else (0.05, 0.05, 0.05)


def _rgb(x) -> RGB:
    a = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    return (round(float(a[0]), 4), round(float(a[1]), 4), round(float(a[2]), 4))
