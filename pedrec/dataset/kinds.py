"""The dataset kinds: one registry through which `pedrec train`, `pedrec eval`, the sim-to-real check and
`simgen stats` open a dataset, so that a kind, its path and its options mean the same everywhere.

A kind opens ``(path, images, options)`` as a sequence of :class:`pedrec.dataset.sample.Sample`; options are
strings (as written in a dataset spec or a training config) and each kind accepts only its own. Torch-free.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from pedrec.dataset.sample import Sample

Opener = Callable[[Path, "Path | None", Mapping[str, str]], Sequence[Sample]]


@dataclass(frozen=True)
class DatasetKind:
    """One kind of dataset: what its path names, the options it accepts and how it opens."""

    name: str
    path: str
    options: tuple[str, ...]
    open: Opener


def _int(options: Mapping[str, str], key: str, default: int, path: Path) -> int:
    value = options.get(key)
    if value is None or value == "":
        return default
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"dataset {path}: option {key}={value!r} is not an integer") from None


def _open_pedrec(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    from pedrec.dataset.reader import DatasetReader

    return DatasetReader(path)


def _open_coco(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    from pedrec.dataset.coco import CocoKeypoints

    return CocoKeypoints(
        path,
        images or path.parent,
        orientations=options.get("mebow") or None,
        require_orientation=bool(_int(options, "require_orientation", 0, path)),
        min_keypoints=_int(options, "min_keypoints", 1, path),
    )


def _open_mebow(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    from pedrec.dataset.coco import CocoKeypoints

    if not options.get("coco"):
        raise ValueError(f"dataset {path}: a MEBOW file needs the option coco=ANN.json (its COCO annotations)")
    ann = Path(options["coco"])
    return CocoKeypoints(ann, images or ann.parent, orientations=path, require_orientation=True)


def _open_h36m(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    """An annotation npz with its image folder (and cameras.pkl) given, or a root folder / npz laid out as
    mmpose does (split and fps pick the npz; images and cameras.pkl found beside it)."""
    from pedrec.dataset.h36m import H36M

    subjects = options.get("subjects")
    kwargs = {"subsample": _int(options, "subsample", 1, path), "subjects": subjects.split("+") if subjects else None}
    if images is not None:
        return H36M(path, images, cameras_file=options.get("cameras") or None, **kwargs)
    if options.get("cameras"):
        raise ValueError(f"dataset {path}: cameras= goes with an image folder (else cameras.pkl is found in the root)")
    return H36M.open(path, split=options.get("split") or "test", fps=_int(options, "fps", 10, path), **kwargs)


def _open_tud(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    from pedrec.dataset.tud import TudMultiview

    return TudMultiview(path, split=options.get("split") or "test")


def _open_real_persons(path: Path, images: Path | None, options: Mapping[str, str]) -> Sequence[Sample]:
    from pedrec.dataset.real_persons import RealPersons

    return RealPersons(path)


#: Every dataset kind, by name.
KINDS: dict[str, DatasetKind] = {k.name: k for k in (
    DatasetKind("pedrec", "a PedRec dataset directory (has manifest.json)", (), _open_pedrec),
    DatasetKind("coco", "a COCO person-keypoints JSON (images: its image folder, default the JSON's folder)",
                ("mebow", "require_orientation", "min_keypoints"), _open_coco),
    DatasetKind("mebow", "a MEBOW orientation JSON (coco=: the COCO keypoints JSON it labels)", ("coco",),
                _open_mebow),
    DatasetKind("h36m", "an mmpose-layout Human3.6M root folder or annotation npz (with images: npz + image "
                "folder + optional cameras)", ("split", "fps", "subsample", "subjects", "cameras"), _open_h36m),
    DatasetKind("tud", "the TUD multiview pedestrians folder", ("split",), _open_tud),
    DatasetKind("real_persons", "a persons.json list (the real-photo check set)", (), _open_real_persons),
)}
KIND_NAMES: tuple[str, ...] = tuple(KINDS)


def dataset_kind(name: str) -> DatasetKind:
    """The registered kind `name`; an unknown name raises ValueError listing the known ones."""
    if name not in KINDS:
        raise ValueError(f"unknown dataset kind {name!r}; known kinds: {', '.join(KIND_NAMES)}")
    return KINDS[name]


def check_options(kind: str, options: Mapping[str, str], where: str) -> None:
    """Raise ValueError naming `where` when `options` has a key that `kind` does not accept."""
    allowed = dataset_kind(kind).options
    bad = sorted(set(options) - set(allowed))
    if bad:
        allowed_text = ", ".join(allowed) or "none"
        raise ValueError(f"{where}: unknown option(s) {bad} for kind {kind!r} (allowed: {allowed_text})")


def open_kind(kind: str, path: str | Path, images: str | Path | None = None,
              options: Mapping[str, str] | None = None) -> Sequence[Sample]:
    """Open the dataset at `path` as a sequence of Samples with the reader of `kind` (see :data:`KINDS`)."""
    opts = dict(options or {})
    check_options(kind, opts, f"dataset {path}")
    return dataset_kind(kind).open(Path(path), None if images in (None, "") else Path(images), opts)
