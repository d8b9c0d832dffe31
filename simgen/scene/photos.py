"""Photo sets: folders of real photographs used behind and under the rendered people.

A photo set is any folder of .jpg/.png images (for example COCO unlabeled2017 or your own street photos). The
shipped set (scenes/assets/photos) also has:
  textures/  photo textures, named road_*, sidewalk_*, ground_*, facade_* (the photo-textured world)
  sky/       panoramas as MuJoCo skybox strips (six square faces stacked: +x -x +y -y +z -z)
  SOURCES.md a table of every file with origin and licence, the horizon row of each background and whether its
             lower part is ground people could stand on (`ground`: yes/no; only those are backdrops)
Every other image is a background. A folder without SOURCES.md gets the default horizon for all its photos, and
all of them are backdrops.
Paths in datasets (`frames/background`) are relative to the set's folder.
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simgen.readonly import read_only_cache
from simgen.scene.scenario_config import SCENES_DIR

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")
TEXTURE_KINDS = ("road", "sidewalk", "ground", "facade")
DEFAULT_HORIZON = 0.5  # fraction of the height from the top, where nothing else is known
SOURCES_FILE = "SOURCES.md"
_ROW = re.compile(r"^\|\s*`([^`]+)`\s*\|\s*([^|]+?)\s*\|(?:\s*(yes|no|-)\s*\|)?")


class PhotoSetError(ValueError):
    """A photo set that cannot be used (names the folder or the file)."""


@dataclass(frozen=True)
class PhotoSet:
    root: Path
    backgrounds: tuple[str, ...]  # paths relative to root
    horizons: dict[str, float] = field(default_factory=dict)
    textures: dict[str, tuple[str, ...]] = field(default_factory=dict)  # kind -> relative paths
    skies: tuple[str, ...] = ()
    no_ground: frozenset[str] = frozenset()  # backgrounds without ground to stand on (SOURCES.md `ground` no)

    @property
    def backdrops(self) -> tuple[str, ...]:
        """The backgrounds people can stand on (all of them when none is marked)."""
        return tuple(b for b in self.backgrounds if b not in self.no_ground) or self.backgrounds

    def horizon(self, rel: str) -> float:
        return self.horizons.get(rel, DEFAULT_HORIZON)

    def path(self, rel: str) -> Path:
        return self.root / rel


def resolve_dir(folder: str | os.PathLike) -> Path:
    """A photo folder as given (absolute, ~, or relative to the working directory), else relative to scenes/."""
    p = Path(os.path.expanduser(str(folder)))
    if p.is_absolute() or p.is_dir():
        return p
    return SCENES_DIR / p


def read_sources(path: Path) -> dict[str, float | None]:
    """The files listed in a SOURCES.md table (first column in backticks) with their horizon (None for '-')."""
    return {f: h for f, (h, _) in _read_table(path).items()}


def _read_table(path: Path) -> dict[str, tuple[float | None, str | None]]:
    """file -> (horizon or None for '-', the `ground` column: 'yes', 'no', '-' or None when the table has none)."""
    out: dict[str, tuple[float | None, str | None]] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _ROW.match(line)
        if m:
            value = m.group(2)
            out[m.group(1)] = (None if value == "-" else float(value), m.group(3))
    return out


@functools.lru_cache(maxsize=8)
def load_photo_set(folder: str) -> PhotoSet:
    """Scan a photo folder; PhotoSetError when it is missing or holds no images (checked before rendering)."""
    root = resolve_dir(folder)
    if not root.is_dir():
        raise PhotoSetError(f"environment.backgrounds_dir: folder not found: {root}")
    files = sorted(
        str(f.relative_to(root)).replace(os.sep, "/")
        for f in root.rglob("*")
        if f.suffix.lower() in IMAGE_SUFFIXES and f.is_file()
    )
    sources = _read_table(root / SOURCES_FILE) if (root / SOURCES_FILE).is_file() else {}
    textures = {k: tuple(f for f in files if f.startswith(f"textures/{k}_")) for k in TEXTURE_KINDS}
    skies = tuple(f for f in files if f.startswith("sky/"))
    backgrounds = tuple(f for f in files if not f.startswith(("textures/", "sky/")))
    if not backgrounds:
        raise PhotoSetError(f"environment.backgrounds_dir: no .jpg/.png images in {root}")
    horizons = {f: float(h) for f, (h, _) in sources.items() if h is not None}
    no_ground = frozenset(f for f, (_, g) in sources.items() if g == "no")
    return PhotoSet(root, backgrounds, horizons, textures, skies, no_ground)


@read_only_cache(maxsize=64)
def _read(path: str) -> np.ndarray:
    from pedrec.dataset.imageio import read_image_file

    return read_image_file(path)  # FileNotFoundError names a missing or unreadable file


def read_photo(photos: PhotoSet, rel: str) -> np.ndarray:
    """RGB uint8 of a photo of the set (cached); a one-line error names a missing or unreadable file."""
    try:
        return _read(str(photos.path(rel)))
    except FileNotFoundError as exc:
        raise PhotoSetError(f"photo set {photos.root}: {exc}") from None
