"""An Anny body as MuJoCo skins: one ``<skin>`` per skeleton body, one texture and material per person.

Each triangle belongs to the skeleton body that dominates its vertices' weights; a skin holds the triangles of
one body with their vertices (a vertex on a part boundary appears in both skins, with the same weights, so the
surface stays closed) and every body that moves those vertices as a bone, bound at its bind pose. MuJoCo takes
one texture coordinate per vertex, so vertices on UV seams are split (one copy per texture coordinate).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from simgen.humanoid.bodies.anny.basis import load_basis
from simgen.humanoid.bodies.anny.body import AnnyBody
from simgen.humanoid.bodies.anny.build import AnnyBuild, build_anny
from simgen.humanoid.bodies.anny.looks_adapter import accessories, paint
from simgen.humanoid.bodies.anny.topology import topology
from simgen.humanoid.looks.body_mesh import REGION_INDEX
from simgen.humanoid.skeleton import BODY_NAMES, LOOSE_GROUP, VISUAL_GROUP

#: Accessories (by the first word of their name) a person carries rather than wears: their pixels are the person's
#: own, but they are no joint's surface, so a joint behind a backpack is self-occluded.
LOOSE_ACCESSORIES = ("backpack", "bag", "handbag", "shoulderbag", "suitcase")


@dataclass(frozen=True)
class PartTopology:
    """The triangles of one skeleton body: local faces (F, 3) into ``vertex`` (mesh vertex per local vertex) and
    ``uv`` (texture coordinate index per local vertex)."""

    body: str
    faces: np.ndarray
    vertex: np.ndarray
    uv: np.ndarray


@functools.lru_cache(maxsize=1)
def part_topology() -> tuple[PartTopology, ...]:
    """The per-body split of Anny's triangles (phenotype-independent), with UV seams split."""
    basis = load_basis()
    topo = topology()
    nv = basis.num_vertices
    dense = np.zeros((nv, len(BODY_NAMES)))
    np.put_along_axis(dense, topo["weight_body"], topo["weights"], axis=1)
    face_body = dense[basis.faces].sum(axis=1).argmax(axis=1)
    out = []
    for i, name in enumerate(BODY_NAMES):
        sel = np.flatnonzero(face_body == i)
        if sel.size == 0:
            continue
        pairs = np.stack([basis.faces[sel].ravel(), basis.face_uv[sel].ravel()], axis=1)
        unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
        out.append(PartTopology(name, inverse.reshape(-1, 3).astype(np.int32), unique[:, 0], unique[:, 1]))
    return tuple(out)


def _quat(r: np.ndarray) -> list[float]:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=np.float64).ravel())
    return q.tolist()


def add_skin(
    spec: object,
    name: str,
    build: AnnyBuild,
    vertices: np.ndarray,
    faces: np.ndarray,
    weights: np.ndarray,
    weight_body: np.ndarray,
    material: str,
    group: int,
    texcoord: np.ndarray | None = None,
) -> None:
    """One skin: ``vertices`` (N, 3) in the bind configuration, skinned with ``weights`` over ``weight_body``
    (N, K, indices into BODY_NAMES) at the build's bind poses."""
    bodies = np.unique(weight_body[weights > 0])
    skin = spec.add_skin(name=name, material=material, group=group)  # type: ignore[attr-defined]
    skin.vert = np.asarray(vertices, dtype=np.float64).ravel().tolist()
    skin.face = np.asarray(faces, dtype=np.int64).ravel().tolist()
    if texcoord is not None:
        skin.texcoord = np.asarray(texcoord, dtype=np.float64).ravel().tolist()
    skin.bodyname = [BODY_NAMES[b] for b in bodies]
    skin.bindpos = build.bind_pos[bodies].ravel().tolist()
    skin.bindquat = [c for b in bodies for c in _quat(build.bind_rot[b])]
    ids, wts = [], []
    for b in bodies:
        rows, cols = np.nonzero((weight_body == b) & (weights > 0))
        ids.append(rows.tolist())
        wts.append(weights[rows, cols].tolist())
    skin.vertid = ids
    skin.vertweight = wts


def add_texture(spec: object, name: str, image: np.ndarray) -> str:
    """A 2D texture from an (H, W, 3) uint8 image whose row 0 is v = 1, and a material using it; returns its name."""
    import mujoco

    img = np.ascontiguousarray(np.flipud(np.asarray(image, dtype=np.uint8)))  # MuJoCo's row 0 is v = 0
    tex = spec.add_texture(  # type: ignore[attr-defined]
        name=f"tex_{name}", type=mujoco.mjtTexture.mjTEXTURE_2D, width=img.shape[1], height=img.shape[0], nchannel=3
    )
    tex.data = img.tobytes()
    mat = spec.add_material(name=f"mat_{name}", rgba=[1, 1, 1, 1], specular=0.15, shininess=0.2)  # type: ignore[attr-defined]
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = f"tex_{name}"
    return f"mat_{name}"


def add_body_skins(spec: object, build: AnnyBuild, appearance: object | None, group: int = VISUAL_GROUP) -> None:
    """The body's skins with its painted texture, and the appearance's accessories (hair, hats, bags)."""
    uv = load_basis().uv
    material = add_texture(spec, "body", paint(appearance, build.body_mesh))
    for part in part_topology():
        add_skin(
            spec,
            f"skin_{part.body}",
            build,
            build.bind_vertices[part.vertex],
            part.faces,
            build.weights[part.vertex],
            build.weight_body[part.vertex],
            material,
            group,
            texcoord=uv[part.uv],
        )
    for k, acc in enumerate(accessories(appearance, build.body_mesh)):
        add_accessory(spec, build, acc, k)


def add_accessory(spec: object, build: AnnyBuild, acc: object, index: int) -> None:
    """An accessory (looks ``Accessory``: rest-pose mesh, colour or texture, the regions it follows) as a skin: each
    vertex takes the weights of the nearest body vertices of those regions; bags are LOOSE_GROUP."""
    from scipy.spatial import cKDTree

    mesh = build.body_mesh
    regions = [REGION_INDEX[r] for r in acc.skin]  # type: ignore[attr-defined]
    candidates = np.flatnonzero(np.isin(mesh.region, regions))  # type: ignore[attr-defined]
    if candidates.size == 0:
        raise ValueError(f"accessory {acc.name!r}: no body vertices in regions {acc.skin}")  # type: ignore[attr-defined]
    verts = np.asarray(acc.vertices, dtype=np.float64)  # type: ignore[attr-defined]
    dist, near = cKDTree(build.rest_vertices[candidates]).query(verts, k=min(4, candidates.size))
    near = candidates[np.atleast_2d(near).reshape(len(verts), -1)]
    inv = 1.0 / np.maximum(np.atleast_2d(dist).reshape(len(verts), -1), 1e-4)
    dense = np.zeros((len(verts), len(BODY_NAMES)))
    for j in range(near.shape[1]):
        np.put_along_axis(
            dense,
            build.weight_body[near[:, j]],
            np.take_along_axis(dense, build.weight_body[near[:, j]], 1) + inv[:, j : j + 1] * build.weights[near[:, j]],
            axis=1,
        )
    dense /= dense.sum(axis=1, keepdims=True)
    k = int((dense > 1e-6).sum(axis=1).max())
    order = np.argsort(-dense, axis=1)[:, :k]
    w = np.take_along_axis(dense, order, axis=1)
    w = np.where(w > 1e-6, w, 0.0)
    w /= w.sum(axis=1, keepdims=True)
    # the accessory is given in the rest pose; the skin needs it in the bind configuration (invert its blend)
    R, t = build.rest_transform()
    blend_r = np.einsum("vk,vkij->vij", w, R[order])
    blend_t = np.einsum("vk,vki->vi", w, t[order])
    bind = np.einsum("vij,vj->vi", np.linalg.inv(blend_r), verts - blend_t)
    texture = getattr(acc, "texture", None)
    name = f"acc{index}_{acc.name}"  # type: ignore[attr-defined]
    if texture is not None:
        material = add_texture(spec, name, texture)
        texcoord = np.asarray(acc.uv, dtype=np.float64)  # type: ignore[attr-defined]
    else:
        material = f"mat_{name}"
        spec.add_material(name=material, rgba=[*acc.rgb, 1.0], specular=0.1, shininess=0.2)  # type: ignore[attr-defined]
        texcoord = None
    loose = acc.name.split("_")[0] in LOOSE_ACCESSORIES  # type: ignore[attr-defined]
    group = LOOSE_GROUP if loose or not getattr(acc, "occludes", True) else VISUAL_GROUP
    add_skin(spec, f"skin_{name}", build, bind, acc.faces, w, order, material, group, texcoord)  # type: ignore[attr-defined]


def add_anny_visuals(spec: object, bodies: dict[str, object], body: AnnyBody, appearance: object | None) -> None:
    """Skins (one per skeleton body), texture and material of an Anny body, plus the look's accessories (a Look;
    a lofted ``Appearance`` or None paints flat colours)."""
    add_body_skins(spec, build_anny(body), appearance, VISUAL_GROUP)
