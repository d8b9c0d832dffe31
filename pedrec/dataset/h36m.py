"""Human3.6M in the layout written by mmpose's ``tools/dataset_converters/preprocess_h36m.py`` -> :class:`Sample`.

Layout (see docs/datasets.md)::

    <root>/images/S1/S1_Directions_1.54138969/S1_Directions_1.54138969_000001.jpg
    <root>/annotation_body3d/cameras.pkl                 {(subject, camera_id): {R, T, f, c, k, p, w, h, ...}}
    <root>/annotation_body3d/fps<F>/h36m_{train,test}.npz   imgname, center, scale, part, S

``part`` is (N, 17, 3) pixels + flag, ``S`` is (N, 17, 4) camera-frame metres + flag, both in the
H36M-17 order of :data:`pedrec.skeleton.H36M17_TO_PEDREC` (a 32-joint ``S``/``part`` is mapped with
:func:`pedrec.skeleton.from_h36m32`). H36M's camera frame has y pointing down; PedRec's points up,
so y is negated. Labels: 2D + 3D (hip-relative mm), no face joints, no visibility, no orientation.
"""

from __future__ import annotations

import pickle
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pedrec.dataset.files import ImageFile, require_dir, require_file
from pedrec.dataset.sample import Sample, SampleList
from pedrec.geometry import intrinsics
from pedrec.skeleton import H36M17_TO_PEDREC, NUM_JOINTS, ROOT_JOINT, from_h36m32

_SEQUENCE = re.compile(r"^(?P<subject>S\d+)_(?P<action>.+?)(?:_(?P<sub>\d+))?\.(?P<camera>\d+)$")
_FRAME = re.compile(r"_(\d+)\.\w+$")

#: Globals a cameras.pkl may reference: numpy arrays and scalars only (no code objects).
_PICKLE_ALLOWED = {
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy", "ndarray"),
    ("numpy", "dtype"),
}


_CAMERA_ARRAYS = frozenset({"R", "T", "f", "c", "k", "p"})


class _ArrayOnlyUnpickler(pickle.Unpickler):
    """Unpickler that refuses every global except numpy array/dtype reconstruction."""

    def find_class(self, module: str, name: str):
        if (module, name) in _PICKLE_ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"global {module}.{name} is not allowed in a camera file")


def load_cameras(path: str | Path) -> dict[tuple[str, str], dict]:
    """Read mmpose's ``cameras.pkl`` without executing code: only dicts, tuples, strings, numbers and
    numpy arrays are accepted. Returns ``{(subject, camera_id): {"f": (2,), "c": (2,), ...}}``."""
    p = require_file(path, "H36M camera file")
    try:
        with p.open("rb") as f:
            cams = _ArrayOnlyUnpickler(f).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError) as e:
        raise ValueError(f"{p}: not a plain camera-parameter pickle ({e})") from None
    if not isinstance(cams, dict):
        raise ValueError(f"{p}: expected a dict keyed by (subject, camera_id)")
    out: dict[tuple[str, str], dict] = {}
    for key, cam in cams.items():
        if not (isinstance(key, tuple) and len(key) == 2) or not isinstance(cam, dict):
            raise ValueError(f"{p}: entry {key!r} is not (subject, camera_id) -> parameters")
        for field in ("f", "c"):
            if field not in cam:
                raise ValueError(f"{p}: camera {key!r} has no field {field!r}")
        try:
            params = {k: (np.asarray(v, dtype=np.float64).reshape(-1) if k in _CAMERA_ARRAYS else v)
                      for k, v in cam.items()}
        except (TypeError, ValueError):
            arrays = sorted(_CAMERA_ARRAYS & set(cam))
            raise ValueError(f"{p}: camera {key!r}: {arrays} must be numeric arrays") from None
        for field in ("f", "c"):
            if params[field].size < 2 or not np.all(np.isfinite(params[field][:2])):
                raise ValueError(f"{p}: camera {key!r}: field {field!r} must hold 2 finite numbers")
        out[(str(key[0]), str(key[1]))] = params
    return out


def parse_imgname(name: str) -> dict[str, object]:
    """``S1/S1_Directions_1.54138969/S1_Directions_1.54138969_000001.jpg`` ->
    subject, action, subaction, camera, frame. Raises ValueError for a name not in that form."""
    parts = name.replace("\\", "/").split("/")
    m = _SEQUENCE.match(parts[-2]) if len(parts) >= 2 else None
    f = _FRAME.search(parts[-1])
    if m is None or f is None:
        raise ValueError(f"H36M image name {name!r} is not '<S>/<S>_<Action>[_<n>].<camera>/..._<frame>.jpg'")
    return {
        "subject": m["subject"],
        "action": m["action"],
        "subaction": m["sub"] or "",
        "camera": m["camera"],
        "frame": int(f.group(1)),
    }


class H36M(SampleList):
    """Human3.6M samples from an mmpose-preprocessed annotation npz.

    Args:
        annotation_file: ``h36m_train.npz`` / ``h36m_test.npz`` (keys imgname, part, S; center/scale unused).
        image_dir: the ``images`` folder that ``imgname`` is relative to.
        cameras_file: ``cameras.pkl``; when given, each sample gets its pixel intrinsics ``K``.
        subsample: keep every n-th entry (the paper trains on H36M subsampled by 10).
        subjects: keep only these subjects (e.g. ``("S9", "S11")``).
        box_scale: the person box is the 2D joint extent scaled by this about its centre (joint
            extents end at wrists, ankles and the head joint, short of the silhouette).
    """

    def __init__(
        self,
        annotation_file: str | Path,
        image_dir: str | Path,
        *,
        cameras_file: str | Path | None = None,
        subsample: int = 1,
        subjects: Sequence[str] | None = None,
        box_scale: float = 1.2,
        dataset_name: str = "h36m",
    ) -> None:
        if subsample < 1:
            raise ValueError(f"subsample must be >= 1, got {subsample}")
        self.annotation_file = require_file(annotation_file, "H36M annotation file")
        self.image_dir = require_dir(image_dir, "H36M image folder")
        self.dataset_name = dataset_name
        path = self.annotation_file
        try:
            npz = np.load(path, allow_pickle=False)
        except (ValueError, OSError) as e:
            raise ValueError(f"{path}: not a readable numpy .npz file ({e})") from None
        fields = {}
        with npz:
            for key in ("imgname", "part", "S"):
                if key not in npz.files:
                    raise ValueError(f"{path}: missing field {key!r} (has: {', '.join(npz.files)})")
                try:
                    fields[key] = npz[key][::subsample]
                except ValueError as e:  # e.g. an object array, which allow_pickle=False refuses
                    raise ValueError(f"{path}: field {key!r} cannot be read ({e})") from None
        names = fields["imgname"]
        try:
            part = np.asarray(fields["part"], dtype=np.float64)
            S = np.asarray(fields["S"], dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{path}: fields 'part' and 'S' must be numeric arrays") from None
        n = len(names)
        if part.shape[0] != n or S.shape[0] != n:
            raise ValueError(f"{path}: imgname, part and S have different lengths")
        if part.ndim != 3 or part.shape[1] not in (17, 32) or part.shape[2] < 2:
            raise ValueError(f"{path}: field 'part' must be (N, 17|32, 2|3), got {part.shape}")
        if S.ndim != 3 or S.shape[1] != part.shape[1] or S.shape[2] < 3:
            raise ValueError(f"{path}: field 'S' must be (N, {part.shape[1]}, 3|4), got {S.shape}")

        self._names = [str(x) for x in names]
        info = [parse_imgname(x) for x in self._names]
        if subjects is not None:
            wanted = set(subjects)
            sel = np.array([i["subject"] in wanted for i in info], dtype=bool).reshape(n)
            part, S = part[sel], S[sel]
            self._names = [x for x, k in zip(self._names, sel, strict=True) if k]
            info = [i for i, k in zip(info, sel, strict=True) if k]
            n = len(self._names)
        self._info = info

        # To PedRec joints: 2D as given, 3D metres -> mm with y flipped to point up.
        flag2d = part[..., 2] > 0 if part.shape[2] > 2 else np.ones(part.shape[:2], dtype=bool)
        flag3d = S[..., 3] > 0 if S.shape[2] > 3 else np.ones(S.shape[:2], dtype=bool)
        if not (np.all(np.isfinite(part[..., :2][flag2d])) and np.all(np.isfinite(S[..., :3][flag3d]))):
            raise ValueError(f"{path}: fields 'part' and 'S' hold NaN or infinite values at labelled joints")
        empty = np.flatnonzero(~flag2d.any(axis=1))
        if len(empty):
            raise ValueError(f"{path}: entry {int(empty[0])} ({self._names[int(empty[0])]}) has no labelled 2D joint")
        cam = S[..., :3] * np.array([1000.0, -1000.0, 1000.0])
        j2 = np.zeros((n, NUM_JOINTS, 2))
        j3 = np.zeros((n, NUM_JOINTS, 3))
        v2 = np.zeros((n, NUM_JOINTS), dtype=bool)
        v3 = np.zeros((n, NUM_JOINTS), dtype=bool)
        if part.shape[1] == 17:
            idx = list(H36M17_TO_PEDREC)
            j2[:, idx], j3[:, idx], v2[:, idx], v3[:, idx] = part[..., :2], cam, flag2d, flag3d
        else:
            j2, m = from_h36m32(part[..., :2])
            j3, _ = from_h36m32(cam)
            v2 = m & from_h36m32(flag2d[..., None])[0][..., 0].astype(bool)
            v3 = m & from_h36m32(flag3d[..., None])[0][..., 0].astype(bool)
        if not np.all(v3[:, ROOT_JOINT]):
            raise ValueError(f"{path}: field 'S' lacks the hip (root) joint in some entries")
        self._env = j3[:, ROOT_JOINT].astype(np.float32)
        self._j3 = np.where(v3[..., None], j3 - j3[:, ROOT_JOINT : ROOT_JOINT + 1], 0.0).astype(np.float32)
        self._j2 = np.where(v2[..., None], j2, 0.0).astype(np.float32)
        self._v2, self._v3 = v2, v3

        big = np.where(v2[..., None], j2, np.nan)
        lo, hi = np.nanmin(big, axis=1), np.nanmax(big, axis=1)
        centre, size = (lo + hi) / 2.0, (hi - lo) * box_scale
        self._boxes = np.concatenate([centre - size / 2.0, size], axis=1).astype(np.float32)

        self.cameras = load_cameras(cameras_file) if cameras_file is not None else None

    @classmethod
    def from_root(cls, root: str | Path, split: str = "train", fps: int = 10, **kwargs) -> H36M:
        """Open ``<root>/annotation_body3d/fps<fps>/h36m_<split>.npz`` with ``<root>/images`` and cameras.pkl."""
        root = require_dir(root, "H36M root folder")
        ann = root / "annotation_body3d" / f"fps{fps}" / f"h36m_{split}.npz"
        cams = root / "annotation_body3d" / "cameras.pkl"
        return cls(ann, root / "images", cameras_file=cams, **kwargs)

    @classmethod
    def open(cls, path: str | Path, split: str = "test", fps: int = 10, **kwargs) -> H36M:
        """H36M from a root folder (``<root>/annotation_body3d/fps<fps>/h36m_<split>.npz``) or one annotation
        npz of that layout; images from ``<root>/images`` (else beside the npz); cameras.pkl when present."""
        path = Path(path)
        if path.is_dir():
            root = path
            npz = root / "annotation_body3d" / f"fps{fps}" / f"h36m_{split}.npz"
            if not npz.is_file():
                raise FileNotFoundError(f"{npz}: H36M annotation file not found (split {split!r}, fps {fps})")
        elif path.is_file():
            npz, root = path, path.parent.parent.parent
        else:
            raise FileNotFoundError(f"{path}: H36M annotation file or root folder not found")
        images = root / "images" if (root / "images").is_dir() else npz.parent
        cameras = root / "annotation_body3d" / "cameras.pkl"
        return cls(npz, images, cameras_file=cameras if cameras.is_file() else None, **kwargs)

    def __len__(self) -> int:
        return len(self._names)

    def image_files(self) -> list[Path]:
        """The image files the samples read, each once."""
        return [self.image_dir / name for name in dict.fromkeys(self._names)]

    def _sample(self, index: int) -> Sample:
        info = self._info[index]
        K = None
        if self.cameras is not None:
            cam = self.cameras.get((str(info["subject"]), str(info["camera"])))
            if cam is None:
                raise ValueError(f"H36M camera file has no camera ({info['subject']}, {info['camera']})")
            K = intrinsics(cam["f"][0], cam["f"][1], cam["c"][0], cam["c"][1])
        return Sample(
            dataset=self.dataset_name,
            image_loader=ImageFile(self.image_dir / self._names[index]),
            bbox=self._boxes[index].copy(),
            joints_2d=self._j2[index].copy(),
            joints_2d_valid=self._v2[index].copy(),
            joints_3d=self._j3[index].copy(),
            joints_3d_valid=self._v3[index].copy(),
            env_position=self._env[index].copy(),
            K=K,
            action=str(info["action"]),
            key=self._names[index],
            meta=dict(info),
        )
