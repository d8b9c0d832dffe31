"""Contact sheet of dressed bodies: each seed's body rendered (MuJoCo offscreen) from the front, three-quarter,
side and back, tiled into one image.

    MUJOCO_GL=egl PYTHONPATH=. python tools/looks_sheet.py --seeds 0-47 --out docs/images/humanoids.jpg

``render_sheet(seeds, out, body_fn=...)`` is the reusable part: body_fn(seed) -> BodyMesh picks the body (default:
the body a scenario draws for that body seed, dressed in the look of the same appearance seed fitted to its age and
sex). The scene is a static textured mesh plus the
accessories as mesh geoms on a grey floor, lit by a key light with shadows and a fill light.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import cv2
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from simgen.humanoid.looks import BodyMesh, accessories, paint_texture  # noqa: E402
from simgen.humanoid.looks.look import Look  # noqa: E402

VIEWS = (("front", 0.0), ("three-quarter", 40.0), ("side", 90.0), ("back", 180.0))


def split_seams(mesh: BodyMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, texcoords, faces) with one vertex per (vertex, uv) pair, as MuJoCo meshes need."""
    pairs = np.stack([mesh.faces.ravel(), mesh.face_uv.ravel()], 1)
    uniq, inv = np.unique(pairs, axis=0, return_inverse=True)
    return mesh.vertices[uniq[:, 0]], mesh.uv[uniq[:, 1]], inv.reshape(-1, 3).astype(np.int32)


def build_model(mesh: BodyMesh, texture: np.ndarray, accs: Sequence, floor: bool = True):
    import mujoco  # noqa: PLC0415

    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = 1024
    spec.visual.global_.offheight = 1024
    spec.visual.quality.shadowsize = 2048
    spec.visual.headlight.ambient = [0.32, 0.32, 0.32]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.75, 0.78, 0.8], rgb2=[0.45, 0.47, 0.5], width=64, height=64)
    wb = spec.worldbody
    wb.add_light(pos=[2.5, -1.5, 4.0], dir=[-0.5, 0.3, -1.0], diffuse=[0.55, 0.53, 0.5], castshadow=True)
    wb.add_light(pos=[-2.0, 2.0, 3.0], dir=[0.5, -0.5, -0.6], diffuse=[0.18, 0.18, 0.2], castshadow=False)
    if floor:
        spec.add_material(name="floor", rgba=[0.55, 0.55, 0.53, 1.0])
        wb.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], material="floor")
    v, uv, f = split_seams(mesh)
    tex = spec.add_texture(name="skin", type=mujoco.mjtTexture.mjTEXTURE_2D, width=texture.shape[1],
                           height=texture.shape[0], nchannel=3)
    tex.data = np.ascontiguousarray(texture[::-1]).tobytes()  # raw data rows run from v = 0 upwards
    spec.add_material(name="skin", textures=["", "skin"], specular=0.15, shininess=0.2)
    spec.add_mesh(name="body", uservert=v.ravel().tolist(), usertexcoord=uv.ravel().tolist(),
                  userface=f.ravel().tolist())
    wb.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="body", material="skin")
    for k, a in enumerate(accs):
        name = f"acc{k}_{a.name}"
        kw = {}
        if a.texture is not None:
            t = spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, width=a.texture.shape[1],
                                 height=a.texture.shape[0], nchannel=3)
            t.data = np.ascontiguousarray(a.texture[::-1]).tobytes()
            spec.add_material(name=name, textures=["", name], specular=0.1, shininess=0.1)
            kw["usertexcoord"] = a.uv.ravel().tolist()
        else:
            spec.add_material(name=name, rgba=[*a.rgb, 1.0], specular=0.12, shininess=0.15)
        spec.add_mesh(name=name, uservert=a.vertices.ravel().tolist(), userface=a.faces.ravel().tolist(), **kw)
        wb.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, material=name)
    return spec.compile()


def render_views(model, mesh: BodyMesh, width: int, height: int,
                 views: Sequence[tuple[str, float]] = VIEWS) -> list[np.ndarray]:
    """RGB images of the model from the given azimuths (degrees; 0 = facing the camera), framed on the body."""
    import mujoco  # noqa: PLC0415

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    out = []
    with mujoco.Renderer(model, height=height, width=width) as r:
        cam = mujoco.MjvCamera()
        cam.lookat[:] = [float(np.mean(mesh.vertices[:, 0])), 0.0, mesh.height * 0.52]
        cam.distance = mesh.height * 1.45
        cam.elevation = -6.0
        for _, az in views:
            cam.azimuth = 180.0 + az  # MuJoCo azimuth 180 looks along +x from the front (camera at +x)
            r.update_scene(data, cam)
            out.append(r.render().copy())
    return out


def default_body(seed: int) -> BodyMesh:
    """The rest surface of the body a scenario draws for body seed `seed` (simgen.humanoid.bodies.anny)."""
    from simgen.humanoid.bodies.anny import build_anny, sample_anny_body  # noqa: PLC0415

    return build_anny(sample_anny_body(seed)).body_mesh


def default_look(seed: int, mesh: BodyMesh) -> Look:
    """The seed's look, fitted to the age and sex of the seed's body, as the planners draw it."""
    from simgen.humanoid.bodies.anny import anny_look, sample_anny_body  # noqa: PLC0415

    return anny_look(seed, sample_anny_body(seed))


def render_sheet(seeds: Sequence[int], out: Path, body_fn: Callable[[int], BodyMesh] = default_body,
                 look_fn: Callable[[int, BodyMesh], Look] = default_look, tile: tuple[int, int] = (80, 176),
                 columns: int = 8, quality: int = 88) -> Path:
    """Render every seed's body in the four VIEWS and tile them (columns bodies per row); write JPG or PNG."""
    from tqdm import tqdm  # noqa: PLC0415

    tw, th = tile
    cells = []
    for seed in tqdm(list(seeds), desc="bodies", unit="body"):
        mesh = body_fn(seed)
        look = look_fn(seed, mesh)
        model = build_model(mesh, paint_texture(look, mesh), accessories(look, mesh))
        ims = render_views(model, mesh, tw * 2, th * 2)
        cells.append(np.concatenate([cv2.resize(i, (tw, th), interpolation=cv2.INTER_AREA) for i in ims], 1))
    rows = []
    for r in range(0, len(cells), columns):
        row = cells[r:r + columns]
        row += [np.zeros_like(cells[0])] * (columns - len(row))
        rows.append(np.concatenate([np.pad(c, ((2, 2), (2, 2), (0, 0)), constant_values=255) for c in row], 1))
    sheet = np.concatenate(rows, 0)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.stem + ".tmp" + out.suffix)
    params = [cv2.IMWRITE_JPEG_QUALITY, quality] if out.suffix.lower() in (".jpg", ".jpeg") else []
    if not cv2.imwrite(str(tmp), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR), params):
        raise OSError(f"could not write {tmp}")
    tmp.replace(out)
    return out


def _parse_seeds(text: str) -> list[int]:
    seeds: list[int] = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            seeds += list(range(int(a), int(b) + 1))
        else:
            seeds.append(int(part))
    return seeds


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="0-47", help="seeds, e.g. 0-47 or 3,5,9")
    ap.add_argument("--out", type=Path, default=Path("docs/images/humanoids.jpg"))
    ap.add_argument("--columns", type=int, default=8)
    a = ap.parse_args(argv)
    print(render_sheet(_parse_seeds(a.seeds), a.out, columns=a.columns))


if __name__ == "__main__":
    main()
