"""Offscreen rendering of RGB, segmentation and depth for one camera, with fast default settings.

MSAA and the shadow-map size cost most on software GL (../shared/reference/machine-notes.md), so they
are settings; they are written into the model's visual options before the GL context is created.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class RenderSettings:
    width: int = 480
    height: int = 360
    msaa_samples: int = 0  # 0 = off
    shadow_size: int = 1024  # shadow map size; 0 disables shadows
    depth: bool = True
    segmentation: bool = True


class FrameRenderer:
    """RGB (+ segmentation + depth) of a model from one of its cameras. Close it explicitly (or use `with`)."""

    def __init__(self, model: mujoco.MjModel, settings: RenderSettings):
        self.settings = settings
        model.vis.quality.offsamples = int(settings.msaa_samples)
        if settings.shadow_size > 0:
            model.vis.quality.shadowsize = int(settings.shadow_size)
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), settings.width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), settings.height)
        self.model = model
        try:
            self.renderer = mujoco.Renderer(model, settings.height, settings.width)
        except Exception as exc:  # mujoco raises FatalError/RuntimeError without a GL context
            from simgen.render.backend import RenderBackendError

            raise RenderBackendError(
                f"cannot create an offscreen renderer ({exc}); set MUJOCO_GL=egl or MUJOCO_GL=osmesa before "
                "mujoco is imported (simgen.render.backend.configure_backend does it)"
            ) from exc
        self.option = mujoco.MjvOption()
        self.option.sitegroup[:] = 0  # sites would show up in images and segmentation
        self.option.flags[mujoco.mjtVisFlag.mjVIS_LIGHT] = 0
        self._shadows = settings.shadow_size > 0

    def render(self, data: mujoco.MjData, camera: int | str) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """(rgb HxWx3 uint8, segmentation HxWx2 int32 or None, depth HxW float32 metres or None)."""
        r = self.renderer
        r.update_scene(data, camera=camera, scene_option=self.option)
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self._shadows
        rgb = r.render().copy()
        seg = depth = None
        if self.settings.segmentation:
            r.enable_segmentation_rendering()
            seg = r.render().copy()
            r.disable_segmentation_rendering()
        if self.settings.depth:
            r.enable_depth_rendering()
            depth = r.render().astype(np.float32)
            r.disable_depth_rendering()
        return rgb, seg, depth

    def skin_vertices(self) -> np.ndarray:
        """(nskinvert, 3) world positions of the skin vertices MuJoCo drew in the last ``render`` (its own skinning),
        in ``model.skin_vertadr`` layout."""
        n = int(self.model.nskinvert)
        return np.array(self.renderer.scene.skinvert[: 3 * n], dtype=np.float64).reshape(n, 3)

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
