"""Where a clip comes from: a BVH file, a CMU AMC file with its ASF skeleton, or a procedural motion by name.

``read_clip_file`` reads a file (scenarios list clip files and folders, ``simgen.scene.actors``); ``open_clip`` also
takes ``builtin:NAME`` (the command line's clip argument).
"""

from __future__ import annotations

from pathlib import Path

from simgen.mocap.clip import Clip

BUILTIN_PREFIX = "builtin:"


def find_asf(amc: Path) -> Path:
    """The ASF skeleton of a CMU AMC file: ``<subject>.asf`` beside ``<subject>_<trial>.amc``, or the only .asf."""
    subject = amc.stem.split("_")[0]
    cand = amc.with_name(f"{subject}.asf")
    if cand.is_file():
        return cand
    asfs = sorted(amc.parent.glob("*.asf"))
    if len(asfs) == 1:
        return asfs[0]
    raise FileNotFoundError(f"{amc}: no skeleton {cand.name} beside it (nor a single .asf in its folder)")


def read_clip_file(path: str | Path, asf: str | Path | None = None) -> Clip:
    """A .bvh file, or a .amc file with ``asf`` (default: the ASF found by `find_asf`)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        from simgen.mocap.bvh import read_bvh

        return read_bvh(path)
    if suffix == ".amc":
        from simgen.mocap.amc import read_amc

        return read_amc(path, Path(asf) if asf else find_asf(path))
    raise ValueError(f"{path}: unknown clip format {suffix!r} (use .bvh, .amc or builtin:NAME)")


def open_clip(spec: str | Path, asf: str | Path | None = None, seed: int = 0) -> Clip:
    """``builtin:NAME`` (a procedural motion of simgen.mocap.procedural.MOTIONS, generated with ``seed``),
    a .bvh file, or a .amc file (``asf`` or the ASF found by `find_asf`)."""
    text = str(spec)
    if text.startswith(BUILTIN_PREFIX):
        from simgen.mocap.procedural import MOTIONS

        name = text[len(BUILTIN_PREFIX) :]
        if name not in MOTIONS:
            raise ValueError(f"unknown built-in motion {name!r}; known: {', '.join(MOTIONS)}")
        return MOTIONS[name](seed=seed)
    path = Path(text)
    if not path.exists():
        raise FileNotFoundError(f"clip not found: {path}")
    try:
        return read_clip_file(path, asf)
    except FileNotFoundError as exc:
        if asf is None and path.suffix.lower() == ".amc":
            raise FileNotFoundError(f"{exc}; pass --asf PATH") from None
        raise
