"""`Trajectory`: a retargeted motion for one actor, and its .npz form (np.savez; load with allow_pickle=False)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_open
from simgen.humanoid.joints import ACTOR_NQ

FORMAT = "simgen.trajectory/1"


@dataclass
class Trajectory:
    """qpos (T, ACTOR_NQ) of one actor in the clip's world (Z up, metres, feet on z = 0); times (T,) seconds;
    fps the nominal rate of the solved frames; rig the rig map name; report the quality dict; frames (T,) the
    source clip frame indices; landmarks (T, 26, 3) the PedRec sites; body the body as plain data
    (simgen.humanoid.bodies.body_to_dict)."""

    qpos: np.ndarray
    fps: float
    times: np.ndarray
    rig: str
    report: dict = field(default_factory=dict)
    frames: np.ndarray | None = None
    landmarks: np.ndarray | None = None
    body: dict | None = None

    def __post_init__(self) -> None:
        self.qpos = np.asarray(self.qpos, dtype=np.float64)
        self.times = np.asarray(self.times, dtype=np.float64)
        if self.qpos.ndim != 2 or self.qpos.shape[1] != ACTOR_NQ:
            raise ValueError(f"Trajectory.qpos must be (T, {ACTOR_NQ}), got {self.qpos.shape}")
        if self.times.shape != (self.qpos.shape[0],):
            raise ValueError(f"Trajectory.times must be ({self.qpos.shape[0]},), got {self.times.shape}")
        if self.frames is not None:
            self.frames = np.asarray(self.frames, dtype=np.int64)
        if self.landmarks is not None:
            self.landmarks = np.asarray(self.landmarks, dtype=np.float64)

    def __len__(self) -> int:
        return int(self.qpos.shape[0])

    def body_params(self) -> object:
        """The body (BodyParams or AnnyBody) this trajectory was solved for (ValueError if it was not recorded)."""
        from simgen.humanoid.bodies import body_from_dict

        if not self.body:
            raise ValueError("this trajectory does not record its body parameters")
        return body_from_dict(self.body)

    def save(self, path: str | Path) -> Path:
        """Write atomically to ``path`` (.npz)."""
        path = Path(path)
        meta = {"format": FORMAT, "fps": self.fps, "rig": self.rig, "report": self.report, "body": self.body}
        arrays = {"qpos": self.qpos, "times": self.times, "meta": np.array(json.dumps(meta))}
        if self.frames is not None:
            arrays["frames"] = self.frames
        if self.landmarks is not None:
            arrays["landmarks"] = self.landmarks
        with atomic_open(path, "wb") as f:
            np.savez(f, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory written by `save` (no pickles)."""
        path = Path(path)
        try:
            z = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise FileNotFoundError(f"trajectory file not found: {path}") from None
        except (ValueError, OSError) as exc:
            raise ValueError(f"{path}: not a trajectory .npz file ({exc})") from None
        with z:
            for key in ("qpos", "times", "meta"):
                if key not in z.files:
                    raise ValueError(f"{path}: missing array {key!r} (has {z.files})")
            try:
                meta = json.loads(str(z["meta"]))
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path}: bad 'meta' JSON: {exc}") from None
            if meta.get("format") != FORMAT:
                raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
            return cls(
                qpos=z["qpos"],
                fps=float(meta["fps"]),
                times=z["times"],
                rig=str(meta["rig"]),
                report=dict(meta.get("report") or {}),
                frames=z["frames"] if "frames" in z.files else None,
                landmarks=z["landmarks"] if "landmarks" in z.files else None,
                body=meta.get("body"),
            )
