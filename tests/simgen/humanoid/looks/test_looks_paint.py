import dataclasses

import numpy as np
import pytest

from simgen.humanoid.looks import paint_texture, sample_look
from simgen.humanoid.looks.body_mesh import REGION_INDEX, BodyMesh
from simgen.humanoid.looks.look import Bottom, Fabric, Shoes, Socks, Top

RED, BLUE, GREEN = (0.8, 0.1, 0.1), (0.1, 0.15, 0.75), (0.1, 0.7, 0.15)


def _vertex_colours(tex: np.ndarray, mesh: BodyMesh, verts: np.ndarray) -> np.ndarray:
    """Texture colours at the UVs of the given vertices (every UV corner of every triangle using them)."""
    sel = np.isin(mesh.faces, verts)
    uv = mesh.uv[mesh.face_uv[sel]]
    size = tex.shape[0]
    col = np.clip((uv[:, 0] * size).astype(int), 0, size - 1)
    row = np.clip(((1.0 - uv[:, 1]) * size).astype(int), 0, size - 1)  # row 0 = v = 1
    return tex[row, col].astype(float) / 255.0


def _dressed(seed: int = 5):
    base = sample_look(seed, age_years=35, femininity=0.3)
    top = Top(kind="tshirt", fabric=Fabric(rgb=RED), sleeve=0.3, hem=0.05, neckline="crew")
    bottom = Bottom(kind="trousers", fabric=Fabric(rgb=BLUE), length=1.0)
    shoes = Shoes(kind="sneakers", rgb=GREEN, sole_rgb=GREEN, accent_rgb=GREEN)
    return dataclasses.replace(base, top=top, outer=None, bottom=bottom, shoes=shoes, socks=Socks("none"))


@pytest.fixture(scope="module")
def dressed_texture(adult_mesh):
    look = _dressed()
    return look, paint_texture(look, adult_mesh)


def _region_verts(mesh, *names):
    return np.flatnonzero(mesh.region_mask(*names))


def test_texture_is_rgb_uint8_and_deterministic(adult_mesh, dressed_texture):
    look, tex = dressed_texture
    assert tex.shape == (1024, 1024, 3) and tex.dtype == np.uint8
    again = paint_texture(look, dataclasses.replace(adult_mesh))  # an equal mesh, another object
    assert np.array_equal(tex, again)
    other = paint_texture(sample_look(6), adult_mesh)
    assert not np.array_equal(tex, other)
    small = paint_texture(look, adult_mesh, size=256)
    assert small.shape == (256, 256, 3)
    with pytest.raises(ValueError, match="power of two"):
        paint_texture(look, adult_mesh, size=1000)


def _closest(colours: np.ndarray, refs: dict[str, tuple]) -> dict[str, float]:
    """Share of colours nearest to each reference colour (by hue-insensitive RGB distance after normalising)."""
    names = list(refs)
    c = colours / np.linalg.norm(colours, axis=1, keepdims=True).clip(1e-6)
    r = np.array([refs[n] for n in names], float)
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    k = np.argmax(c @ r.T, axis=1)
    return {n: float(np.mean(k == i)) for i, n in enumerate(names)}


def test_garments_land_on_their_body_regions(adult_mesh, dressed_texture):
    look, tex = dressed_texture
    refs = {"top": RED, "bottom": BLUE, "shoes": GREEN, "skin": look.skin.rgb}
    m = adult_mesh
    lm = m.landmarks
    v = m.vertices
    chest = _region_verts(m, "chest", "belly", "upper_back")
    chest = chest[v[chest, 2] < lm["left_shoulder"][2] - 0.08]  # away from the neckline
    assert _closest(_vertex_colours(tex, m, chest), refs)["top"] > 0.9
    thighs = _region_verts(m, "left_thigh", "right_thigh", "left_shin", "right_shin")
    knee_z = lm["left_knee"][2]
    thighs = thighs[np.abs(v[thighs, 2] - knee_z) < 0.25]
    assert _closest(_vertex_colours(tex, m, thighs), refs)["bottom"] > 0.9
    soles = _region_verts(m, "left_foot", "right_foot")
    soles = soles[v[soles, 2] < 0.03]
    assert _closest(_vertex_colours(tex, m, soles), refs)["shoes"] > 0.9
    hands = _region_verts(m, "left_hand", "right_hand")
    assert _closest(_vertex_colours(tex, m, hands), refs)["skin"] > 0.9
    forearms = _region_verts(m, "left_forearm", "right_forearm")  # short sleeves: bare forearms
    assert _closest(_vertex_colours(tex, m, forearms), refs)["skin"] > 0.85
    upper = _region_verts(m, "left_upper_arm", "right_upper_arm")
    near_shoulder = upper[np.linalg.norm(v[upper] - lm["left_shoulder"], axis=1).clip(0) < 0.12]
    near_shoulder = np.concatenate([near_shoulder, upper[np.linalg.norm(v[upper] - lm["right_shoulder"], axis=1)
                                                         < 0.12]])
    assert _closest(_vertex_colours(tex, m, near_shoulder), refs)["top"] > 0.8


def test_face_and_eyes_are_painted(adult_mesh):
    look = dataclasses.replace(sample_look(2), face=dataclasses.replace(sample_look(2).face, iris_rgb=(0.1, 0.3, 0.8)))
    tex = paint_texture(look, adult_mesh)
    m = adult_mesh
    eyes = _region_verts(m, "eyes")
    v = m.vertices
    # Per eye: the front-most vertices are the pupil/iris, the side ones sclera.
    for sign in (1, -1):
        e = eyes[np.sign(v[eyes, 1]) == sign]
        front = e[np.argsort(-v[e, 0])[:6]]
        side = e[np.argsort(np.abs(v[e, 1] - v[e, 1].mean()))[-6:]]
        cf = _vertex_colours(tex, m, front).mean(0)
        cs = _vertex_colours(tex, m, side).mean(0)
        assert cf.mean() < 0.35 and cs.mean() > 0.55, (cf, cs)  # dark iris/pupil in front, white sclera aside
    lips = np.flatnonzero((m.region == REGION_INDEX["face"]) & (np.linalg.norm(v - m.landmarks["mouth"], axis=1)
                                                                < 0.006))
    skin = np.asarray(look.skin.rgb)
    lip_c = _vertex_colours(tex, m, lips).mean(0)
    cheek = np.flatnonzero((m.region == REGION_INDEX["face"]) & (np.abs(v[:, 1]) > 0.045) & (v[:, 2] <
                                                                                              m.landmarks["nose"][2]))
    cheek_c = _vertex_colours(tex, m, cheek).mean(0)
    assert np.linalg.norm(lip_c - cheek_c) > 0.05  # lips stand out from the cheeks
    assert np.linalg.norm(cheek_c - skin) < 0.2


def test_front_and_back_differ_like_real_clothes(adult_mesh):
    base = _dressed()
    top = dataclasses.replace(base.top, print="text", print_rgb=(0.95, 0.95, 0.95), print_seed=3)
    tex = paint_texture(dataclasses.replace(base, top=top), adult_mesh)
    m = adult_mesh
    v = m.vertices
    zs = m.landmarks["left_shoulder"][2]
    band = np.flatnonzero(m.region_mask("chest", "upper_back") & (v[:, 2] < zs - 0.05) & (v[:, 2] > zs - 0.25)
                          & (np.abs(v[:, 1]) < 0.1))
    front, back = band[v[band, 0] > m.landmarks["neck"][0]], band[v[band, 0] < m.landmarks["neck"][0]]
    white_front = np.mean(_vertex_colours(tex, m, front).min(1) > 0.7)
    white_back = np.mean(_vertex_colours(tex, m, back).min(1) > 0.7)
    assert white_front > 0.08 and white_back < 0.01


def test_child_body_is_painted(child_mesh):
    look = sample_look(4, age_years=7, femininity=0.2)
    tex = paint_texture(look, child_mesh)
    assert tex.shape == (1024, 1024, 3) and tex.std() > 10
