"""The body surface that looks paints: ``BodyMesh`` (a rest-pose mesh with UVs, regions and landmarks).

The bodies side (simgen/humanoid, the Anny provider) produces BodyMesh instances; looks only reads them.
Frame: the skeleton's rest pose, metres, z up, facing +x, the body's left side at +y, soles at z = 0.

Regions (``REGIONS``, one per vertex). What each holds, so both sides draw the same lines:

- head: skull, scalp, ears, back and top of the head. face: the front of the head (forehead, cheeks, nose,
  lips, chin, eyelids) in front of the ears and below the hairline; ``split_face`` draws that line.
- neck: from below the jaw to the collar line (neck bones).
- chest / belly: the front of the torso above / below the bottom of the rib cage; upper_back / lower_back:
  the back likewise; pelvis: hips, buttocks and groin (pelvis bones). ``split_torso`` draws these lines.
- left_/right_ upper_arm (shoulder to elbow), forearm (elbow to wrist), hand; thigh (hip to knee),
  shin (knee to ankle), foot (ankle down, toes included). Left is the body's own left (+y).
- eyes: the eyeballs (both shells, front and back); eye_sockets: the cavities behind the eyelids;
  mouth_inside: the mouth cavity and the tongue.

Landmarks: joint landmarks are joint centres (inside the body) as the skeleton has them; face landmarks
(nose, eyes, ears, mouth, chin, head_top) lie on the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REGIONS: tuple[str, ...] = (
    "head", "face", "neck", "chest", "belly", "upper_back", "lower_back", "pelvis",
    "left_upper_arm", "right_upper_arm", "left_forearm", "right_forearm", "left_hand", "right_hand",
    "left_thigh", "right_thigh", "left_shin", "right_shin", "left_foot", "right_foot",
    "eyes", "eye_sockets", "mouth_inside",
)
REGION_INDEX: dict[str, int] = {name: i for i, name in enumerate(REGIONS)}

#: Landmarks every BodyMesh carries (rest-pose points, shape (3,)).
LANDMARKS: tuple[str, ...] = (
    "nose", "left_eye", "right_eye", "left_ear", "right_ear", "head_top", "chin", "mouth", "neck",
    "spine_top", "pelvis",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
    "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle", "left_toe", "right_toe",
)


@dataclass(frozen=True, eq=False)
class BodyMesh:
    """A body surface in its rest pose (the skeleton's rest pose: z up, facing +x, left side at +y, soles at
    z=0), metres. UV seams are explicit: a vertex may carry several texture coordinates.

    vertices (V, 3) float32; faces (F, 3) int32, counter-clockwise seen from outside; uv (T, 2) float32, u right,
    v up (OpenGL / MuJoCo); face_uv (F, 3) int32 indices into uv per triangle corner; region (V,) int16 indices
    into REGIONS; landmarks: LANDMARKS -> (3,) points; height: standing height (m).
    """

    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray
    face_uv: np.ndarray
    region: np.ndarray
    landmarks: dict[str, np.ndarray]
    height: float

    def __post_init__(self) -> None:
        validate_body_mesh(self)

    def region_mask(self, *names: str) -> np.ndarray:
        """(V,) bool: the vertices in any of the named regions."""
        return np.isin(self.region, [REGION_INDEX[n] for n in names])


def validate_body_mesh(mesh: BodyMesh) -> None:
    """Raise ValueError naming the first field that breaks the BodyMesh contract."""
    v, f, uv, fuv, reg = mesh.vertices, mesh.faces, mesh.uv, mesh.face_uv, mesh.region
    checks = (
        ("vertices", v.ndim == 2 and v.shape[1] == 3 and v.dtype == np.float32, "(V, 3) float32"),
        ("faces", f.ndim == 2 and f.shape[1] == 3 and f.dtype == np.int32, "(F, 3) int32"),
        ("uv", uv.ndim == 2 and uv.shape[1] == 2 and uv.dtype == np.float32, "(T, 2) float32"),
        ("face_uv", fuv.shape == f.shape and fuv.dtype == np.int32, "(F, 3) int32 like faces"),
        ("region", reg.shape == (len(v),) and reg.dtype == np.int16, "(V,) int16"),
    )
    for name, ok, want in checks:
        if not ok:
            raise ValueError(f"BodyMesh.{name} must be {want}")
    if len(f) and (f.min() < 0 or f.max() >= len(v)):
        raise ValueError("BodyMesh.faces index outside vertices")
    if len(fuv) and (fuv.min() < 0 or fuv.max() >= len(uv)):
        raise ValueError("BodyMesh.face_uv index outside uv")
    if len(reg) and (reg.min() < 0 or reg.max() >= len(REGIONS)):
        raise ValueError(f"BodyMesh.region must index REGIONS (0..{len(REGIONS) - 1})")
    missing = [k for k in LANDMARKS if k not in mesh.landmarks]
    if missing:
        raise ValueError(f"BodyMesh.landmarks lacks {', '.join(missing)}")
    for k, p in mesh.landmarks.items():
        if np.shape(p) != (3,):
            raise ValueError(f"BodyMesh.landmarks[{k!r}] must have shape (3,)")
    if not mesh.height > 0:
        raise ValueError("BodyMesh.height must be positive")


def split_face(vertices: np.ndarray, landmarks: dict[str, np.ndarray]) -> np.ndarray:
    """(V,) bool: which of the given head vertices belong to the face (in front of the ears, below the hairline).

    The hairline is a plane tilted back over the forehead: 45 % of the way from the eyes to the head top at the
    front, rising towards the ears. Used to split an Anny "head" part into REGIONS' head and face.
    """
    ears = 0.5 * (landmarks["left_ear"] + landmarks["right_ear"])
    eyes = 0.5 * (landmarks["left_eye"] + landmarks["right_eye"])
    fwd = eyes[0] - ears[0]
    front = vertices[:, 0] > ears[0] + 0.25 * fwd
    hair_z = eyes[2] + 0.45 * (landmarks["head_top"][2] - eyes[2])
    below = vertices[:, 2] < hair_z + 0.6 * (eyes[0] - vertices[:, 0]).clip(0)
    return front & below


def split_torso(vertices: np.ndarray, landmarks: dict[str, np.ndarray]) -> np.ndarray:
    """(V,) int16 REGIONS index per torso vertex: chest / belly / upper_back / lower_back (above the pelvis) by the
    rib line (60 % of the way from the pelvis to the shoulders) and front/back by the vertical plane through the
    neck and pelvis joints.

    The caller keeps its own pelvis vertices (from the pelvis bones); this only splits the trunk above them.
    """
    sh = 0.5 * (landmarks["left_shoulder"] + landmarks["right_shoulder"])
    pel = landmarks["pelvis"]
    rib_z = pel[2] + 0.6 * (sh[2] - pel[2])
    spine_x = 0.5 * (landmarks["neck"][0] + pel[0])
    front = vertices[:, 0] >= spine_x
    upper = vertices[:, 2] >= rib_z
    out = np.where(front, np.where(upper, REGION_INDEX["chest"], REGION_INDEX["belly"]),
                   np.where(upper, REGION_INDEX["upper_back"], REGION_INDEX["lower_back"]))
    return out.astype(np.int16)
