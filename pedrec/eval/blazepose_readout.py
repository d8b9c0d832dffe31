"""Off-the-shelf BlazePose as a predictor: what a user would pick instead of training PedRecNet.

MediaPipe's pose landmark network (BlazePose GHUM full, the weights of the mediapipe 0.10.14 wheel, run in torch by
:mod:`pedrec.nn.backbones.blazepose`) on the 256 x 256 person crop of each box, its outputs read out in PedRec
terms, no training:
- 2D joints: its landmarks (input pixels), mapped to the 26 PedRec joints (:func:`pedrec.skeleton.from_blazepose33`);
- 3D joints: its world landmarks (metres, origin between the hips, x right, y down, z away from the camera) in
  PedRec's camera axes (y up) and mm;
- visibility: the sigmoid of its per-landmark visibility logits;
- body orientation: :func:`pedrec.geometry.body_direction_from_joints` of those 3D joints; head orientation:
  :func:`pedrec.geometry.head_direction_from_joints`. The landmarks live in the crop's axes, so the phi is
  crop-relative: the allocentric frame.

MediaPipe's own pipeline first finds the person with a detector and rotates the crop upright; here the crop is the
given box (as for PedRecNet), not rotated. Use it as ``builtin:blazepose`` wherever a checkpoint is asked for
(:func:`pedrec.eval.inference.load_predictor`).
"""

from __future__ import annotations

import numpy as np

from pedrec.codecs import IMAGENET_MEAN, IMAGENET_STD, encode_joints_3d
from pedrec.geometry import body_direction_from_joints, direction_to_angles, head_direction_from_joints
from pedrec.skeleton import BLAZEPOSE33, ROOT_JOINT, blazepose33_matrix, from_blazepose33

NAME = "builtin:blazepose"


def _angles(direction: np.ndarray) -> np.ndarray:
    """[theta, phi] degrees of directions (N, 3); a degenerate one faces the camera (90, 270)."""
    ok = np.linalg.norm(direction, axis=-1) > 1e-9
    safe = np.where(ok[:, None], direction, np.array([0.0, 0.0, -1.0]))
    return direction_to_angles(safe)


class BlazePosePredictor:
    """A :class:`pedrec.eval.inference.Predictor` running BlazePose (see the module doc)."""

    orientation_frame = "allocentric"

    def __init__(self, device: str = "cpu") -> None:
        import torch

        from pedrec.nn.backbones.blazepose import NATIVE_SIZE, landmark_network

        self.torch = torch
        self.device = torch.device(device)
        self.net = landmark_network().to(self.device)
        self.input_size = NATIVE_SIZE
        self.parts = blazepose33_matrix() != 0  # the landmarks each PedRec joint is made of
        self._mean = IMAGENET_MEAN.reshape(1, 3, 1, 1)
        self._std = IMAGENET_STD.reshape(1, 3, 1, 1)

    def __call__(self, images: np.ndarray) -> dict[str, np.ndarray]:
        torch = self.torch
        rgb = np.asarray(images, dtype=np.float32) * self._std + self._mean  # back to RGB in [0, 1]
        with torch.no_grad():
            landmarks, world, flag, _ = self.net(torch.from_numpy(np.ascontiguousarray(rgb)).to(self.device))
        lm = landmarks[:, : len(BLAZEPOSE33)].double().cpu().numpy()
        wl = world[:, : len(BLAZEPOSE33)].double().cpu().numpy()
        h, w = self.input_size
        j2d = from_blazepose33(lm[..., :2]) / np.array([w, h])
        vis_landmark = 1.0 / (1.0 + np.exp(-lm[..., 3]))
        # a joint made of several landmarks is as visible as the least visible of them
        vis = np.stack([vis_landmark[:, p].min(axis=1) for p in self.parts], axis=1)
        j3d = from_blazepose33(wl) * np.array([1.0, -1.0, 1.0]) * 1000.0
        j3d -= j3d[:, ROOT_JOINT : ROOT_JOINT + 1]
        body = _angles(body_direction_from_joints(j3d))
        head = _angles(head_direction_from_joints(j3d))
        orientation = np.stack([body, head], axis=1) / np.array([180.0, 360.0])
        confidence = np.repeat(flag.double().cpu().numpy()[:, None], 2, axis=1)
        return {
            "joints_2d": j2d.astype(np.float32),
            "joints_3d": np.clip(encode_joints_3d(j3d), 0.0, 1.0).astype(np.float32),
            "visibility": vis.astype(np.float32),
            "orientation": orientation.astype(np.float32),
            "phi_confidence": confidence.astype(np.float32),
        }
