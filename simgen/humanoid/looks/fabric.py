"""Fabric colours at texels: weave grain, patterns (stripes, checks, plaid, dots, florals, camo), prints.

Patterns are functions of a metric surface coordinate (pu around, pv along, metres), so their scale is the same
on every body and garment part. Grain and wrinkle noise are image-space noise fields of the texture (cheap; the
seams they cross are invisible at their low amplitude). Print artwork (text, logos, graphics, numbers) is drawn
with OpenCV's own Hershey vector fonts and shapes, no image assets.
"""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.look import Fabric
from simgen.readonly import read_only_cache


@read_only_cache(maxsize=4)
def noise_bank(work: int) -> dict[str, np.ndarray]:
    """Fixed noise images (2*work square, float32, about zero mean, unit-ish amplitude)."""
    rng = np.random.default_rng(12345)
    s = 2 * work

    def field(cells: int) -> np.ndarray:
        a = rng.standard_normal((max(cells, 2), max(cells, 2))).astype(np.float32)
        return cv2.resize(a, (s, s), interpolation=cv2.INTER_CUBIC)

    fine = cv2.GaussianBlur(rng.standard_normal((s, s)).astype(np.float32), (0, 0), 0.7) * 2.2
    streak = cv2.resize(rng.standard_normal((s // 16, s)).astype(np.float32), (s, s), interpolation=cv2.INTER_LINEAR)
    return {"fine": fine, "mid": field(s // 12), "low": field(s // 96) * 0.8, "streak": streak}


class Noise:
    """Noise samplers at a set of texels, offset per look so two looks get different grain."""

    def __init__(self, work: int, rows: np.ndarray, cols: np.ndarray, seed: int):
        self.bank = noise_bank(work)
        r = np.random.default_rng(seed)
        s = 2 * work
        self.r = ((rows + int(r.integers(s))) % s).astype(np.intp)
        self.c = ((cols + int(r.integers(s))) % s).astype(np.intp)

    def __call__(self, name: str, idx: np.ndarray | None = None) -> np.ndarray:
        img = self.bank[name]
        if idx is None:
            return img[self.r, self.c]
        return img[self.r[idx], self.c[idx]]


def _smooth_band(x: np.ndarray, duty: float, aa: float) -> np.ndarray:
    """1 inside the first duty share of each unit period of x, 0 outside, with soft edges of width aa."""
    f = x - np.floor(x)
    d = np.minimum(np.abs(f - duty / 2), 1.0 - np.abs(f - duty / 2))  # distance to the band centre
    return np.clip((duty / 2 - d) / max(aa, 1e-4) + 0.5, 0.0, 1.0)


@read_only_cache(maxsize=64)
def pattern_tile(pattern: str, seed: int, n: int = 96) -> np.ndarray:
    """(n, n, 2) float32 tile: channel 0 = share of colour 2, channel 1 = share of a third accent colour."""
    rng = np.random.default_rng(seed)
    ch0, ch1 = np.zeros((n, n), np.float32), np.zeros((n, n), np.float32)
    if pattern == "floral":
        for _ in range(int(rng.integers(4, 9))):
            cx, cy = rng.uniform(0, n, 2)
            r = rng.uniform(0.06, 0.12) * n
            petals = int(rng.integers(4, 7))
            for k in range(petals):
                a = 2 * np.pi * k / petals + rng.uniform(0, 0.5)
                for ox in (-n, 0, n):
                    for oy in (-n, 0, n):
                        c = (int(cx + ox + 0.6 * r * np.cos(a)), int(cy + oy + 0.6 * r * np.sin(a)))
                        cv2.circle(ch0, c, max(int(0.45 * r), 1), 1.0, -1, cv2.LINE_AA)
            for ox in (-n, 0, n):
                for oy in (-n, 0, n):
                    cv2.circle(ch1, (int(cx + ox), int(cy + oy)), max(int(0.3 * r), 1), 1.0, -1,
                               cv2.LINE_AA)
            # a leaf
            lx, ly = cx + 1.3 * r, cy + 0.6 * r
            cv2.ellipse(ch1, (int(lx) % n, int(ly) % n), (max(int(0.5 * r), 1), max(int(0.2 * r), 1)),
                        float(rng.uniform(0, 180)), 0, 360, 0.6, -1, cv2.LINE_AA)
    elif pattern == "camo":
        a = rng.standard_normal((8, 8)).astype(np.float32)
        a = cv2.resize(np.tile(a, (3, 3)), (3 * n, 3 * n), interpolation=cv2.INTER_CUBIC)[n:2 * n, n:2 * n]
        b = rng.standard_normal((6, 6)).astype(np.float32)
        b = cv2.resize(np.tile(b, (3, 3)), (3 * n, 3 * n), interpolation=cv2.INTER_CUBIC)[n:2 * n, n:2 * n]
        ch0 = (a > 0.15).astype(np.float32)
        ch1 = ((b > 0.6) & (a <= 0.15)).astype(np.float32)
    return np.stack([ch0, ch1], axis=2)


def _sample_tile(tile: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    n = tile.shape[0]
    i = (np.floor(v * n).astype(np.int64)) % n
    j = (np.floor(u * n).astype(np.int64)) % n
    return tile[i, j]


def fabric_colour(fab: Fabric, pu: np.ndarray, pv: np.ndarray, noise: Noise, idx: np.ndarray,
                  texel_m: float) -> np.ndarray:
    """(n, 3) float32 sRGB of fabric at texels idx with surface coordinates (pu, pv) in metres."""
    c1 = np.asarray(fab.rgb, np.float32)
    c2 = np.asarray(fab.rgb2, np.float32)
    out = np.broadcast_to(c1, (len(idx), 3)).copy()
    s = max(fab.scale, 1e-3)
    aa = texel_m / s
    pat = fab.pattern
    mix = None
    if pat == "heather":
        mix = np.clip(0.5 + 0.35 * noise("fine", idx), 0, 1) * 0.55
    elif pat == "stripes":
        mix = _smooth_band(pv / s, 0.45, aa)
    elif pat == "pinstripes":
        mix = _smooth_band(pu / (s * 0.6), 0.1, aa / 0.6) * 0.9
    elif pat == "checks":  # gingham: both directions, overlap darkest
        a = _smooth_band(pu / s, 0.5, aa)
        b = _smooth_band(pv / s, 0.5, aa)
        mix = 0.5 * a + 0.5 * b
    elif pat == "plaid":
        a = 0.6 * _smooth_band(pu / (2 * s), 0.35, aa / 2) + 0.4 * _smooth_band(pu / (2 * s) + 0.5, 0.1, aa / 2)
        b = 0.6 * _smooth_band(pv / (2 * s), 0.35, aa / 2) + 0.4 * _smooth_band(pv / (2 * s) + 0.5, 0.1, aa / 2)
        mix = np.clip(0.55 * a + 0.55 * b, 0, 1)
        thin = np.maximum(_smooth_band(pu / (2 * s) + 0.27, 0.04, aa / 2), _smooth_band(pv / (2 * s) + 0.27, 0.04,
                                                                                        aa / 2))
        lum = float(c1 @ np.array([0.3, 0.59, 0.11]))
        accent = np.array([0.92, 0.9, 0.85] if lum < 0.45 else [0.08, 0.08, 0.1], np.float32)
        out += (accent - out) * (0.7 * thin)[:, None]
    elif pat == "dots":
        fu = pu / s - np.floor(pu / s) - 0.5
        row = np.floor(pv / s)
        fu = np.where(row % 2 == 0, fu, (fu + 1.0) % 1.0 - 0.5)
        fv = pv / s - row - 0.5
        d = np.sqrt(fu * fu + fv * fv)
        mix = np.clip((0.22 - d) / max(aa, 1e-3) + 0.5, 0, 1)
    elif pat in ("floral", "camo"):
        t = _sample_tile(pattern_tile(pat, fab.seed % 997), pu / (3 * s), pv / (3 * s))
        mix = t[:, 0]
        accent = (np.array([0.25, 0.45, 0.2], np.float32) if pat == "floral" else np.array([0.1, 0.1, 0.08],
                                                                                          np.float32))
        if pat == "floral":
            accent = 0.5 * accent + 0.5 * np.array(fab.rgb2[::-1], np.float32)
        out += (accent - out) * t[:, 1:2]
    if mix is not None:
        out += (c2 - out) * mix[:, None]
    return out * _grain(fab.weave, noise, idx, pv)[:, None]


def _grain(weave: str, noise: Noise, idx: np.ndarray, pv: np.ndarray) -> np.ndarray:
    """Multiplicative brightness of the weave."""
    if weave == "denim":
        return 1.0 + 0.07 * noise("streak", idx) + 0.06 * noise("fine", idx) + 0.05 * noise("mid", idx)
    if weave == "wool":
        return 1.0 + 0.05 * noise("mid", idx) + 0.05 * noise("fine", idx)
    if weave == "leather":
        return 1.0 + 0.08 * noise("low", idx) + 0.015 * noise("fine", idx)
    if weave == "linen":
        return 1.0 + 0.06 * noise("fine", idx) + 0.04 * noise("streak", idx)
    if weave == "knit":
        return 1.0 + 0.035 * noise("fine", idx) + 0.02 * noise("mid", idx)
    return 1.0 + 0.03 * noise("fine", idx) + 0.02 * noise("mid", idx)


_SYLLABLES = ("NOR", "TH", "SUR", "F", "CLU", "B", "ATH", "LE", "TIC", "CI", "TY", "SPO", "RT", "WA", "VE", "MO",
              "UN", "TAIN", "RI", "VER", "STA", "TE", "OR", "IG", "INAL", "CO", "AST", "BAY", "PARK", "LAB", "ZO",
              "NE", "KI", "NG", "DOM", "TEAM", "ROCK", "WILD", "SUN", "BLUE", "GO", "RUN", "FREE")
_FONTS = (cv2.FONT_HERSHEY_SIMPLEX, cv2.FONT_HERSHEY_DUPLEX, cv2.FONT_HERSHEY_TRIPLEX, cv2.FONT_HERSHEY_COMPLEX,
          cv2.FONT_HERSHEY_PLAIN)


def _word(rng: np.random.Generator) -> str:
    return "".join(str(rng.choice(_SYLLABLES)) for _ in range(int(rng.integers(1, 4))))[:9]


@read_only_cache(maxsize=64)
def print_art(kind: str, seed: int, h: int = 96, w: int = 128) -> np.ndarray:
    """(h, w) float32 coverage of a garment print (text, logo, graphic, number) drawn from seed."""
    rng = np.random.default_rng(seed)
    img = np.zeros((h, w), np.uint8)
    font = _FONTS[int(rng.integers(len(_FONTS)))]
    thick = int(rng.integers(2, 5))

    def text_line(txt: str, y: int, width: float) -> None:
        (tw, th), _ = cv2.getTextSize(txt, font, 1.0, thick)
        sc = min(width * w / max(tw, 1), 0.35 * h / max(th, 1))
        (tw, th), _ = cv2.getTextSize(txt, font, sc, thick)
        cv2.putText(img, txt, (int((w - tw) / 2), int(y + th / 2)), font, sc, 255, thick, cv2.LINE_AA)

    if kind == "text":
        lines = int(rng.integers(1, 4))
        for k in range(lines):
            text_line(_word(rng) if rng.random() < 0.85 else str(int(rng.integers(1950, 2030))),
                      int(h * (k + 1) / (lines + 1)), 0.9 if k == 0 else 0.6)
    elif kind == "number":
        text_line(str(int(rng.integers(1, 99))), h // 2, 0.7)
    elif kind == "logo":
        c = (w // 2, h // 2)
        r = int(0.35 * h)
        shape = int(rng.integers(4))
        if shape == 0:
            cv2.circle(img, c, r, 255, -1, cv2.LINE_AA)
            cv2.circle(img, c, int(r * 0.6), 0, -1, cv2.LINE_AA)
            cv2.circle(img, c, int(r * 0.35), 255, -1, cv2.LINE_AA)
        elif shape == 1:
            pts = np.array([[c[0] - r, c[1] + r // 2], [c[0], c[1] - r], [c[0] + r, c[1] + r // 2]], np.int32)
            cv2.fillPoly(img, [pts], 255, cv2.LINE_AA)
        elif shape == 2:  # a swoosh-like arc
            cv2.ellipse(img, c, (r, r // 2), -20, 20, 200, 255, max(thick * 2, 4), cv2.LINE_AA)
        else:
            letter = chr(int(rng.integers(65, 91)))
            cv2.circle(img, c, r, 255, 3, cv2.LINE_AA)
            (tw, th), _ = cv2.getTextSize(letter, font, 1.0, thick)
            sc = 1.1 * r / max(th, 1)
            (tw, th), _ = cv2.getTextSize(letter, font, sc, thick)
            cv2.putText(img, letter, (c[0] - tw // 2, c[1] + th // 2), font, sc, 255, thick, cv2.LINE_AA)
    elif kind == "graphic":
        for _ in range(int(rng.integers(2, 6))):
            t = int(rng.integers(3))
            x, y = int(rng.integers(w // 5, 4 * w // 5)), int(rng.integers(h // 5, 4 * h // 5))
            s = int(rng.integers(h // 8, h // 3))
            if t == 0:
                cv2.circle(img, (x, y), s, int(rng.integers(128, 256)), -1, cv2.LINE_AA)
            elif t == 1:
                cv2.rectangle(img, (x - s, y - s // 2), (x + s, y + s // 2), int(rng.integers(128, 256)), -1)
            else:
                cv2.line(img, (x - s, y + s), (x + s, y - s), 255, int(rng.integers(2, 6)), cv2.LINE_AA)
        if rng.random() < 0.5:
            text_line(_word(rng), int(0.85 * h), 0.7)
    return img.astype(np.float32) / 255.0


def fabric_image(fab: Fabric, width_m: float, z_top: float, height_m: float, size: int = 128) -> np.ndarray:
    """(size, size, 3) uint8 swatch of fab for a shell: columns run width_m around, rows run down from z_top
    (row 0 = the top = v 1), in the same pattern coordinates (pv = height) as the painted body."""
    rows, cols = np.divmod(np.arange(size * size), size)
    pu = ((cols + 0.5) / size * width_m).astype(np.float32)
    pv = (z_top - (rows + 0.5) / size * height_m).astype(np.float32)
    noise = Noise(size, rows, cols, fab.seed)
    col = fabric_colour(fab, pu, pv, noise, np.arange(size * size), max(width_m, height_m) / size)
    return (np.clip(col, 0, 1) * 255 + 0.5).astype(np.uint8).reshape(size, size, 3)
