import dataclasses

import numpy as np
import pytest

from simgen.humanoid.looks import REGIONS, accessories, sample_look
from simgen.humanoid.looks.hair import Head
from simgen.humanoid.looks.look import HAIR_STYLES, HEADWEAR, Bag, Hair, Headwear


def _check(acc, mesh):
    assert acc.vertices.ndim == 2 and acc.vertices.shape[1] == 3 and acc.vertices.dtype == np.float32
    assert acc.faces.dtype == np.int32 and acc.faces.min() >= 0 and acc.faces.max() < len(acc.vertices)
    assert set(acc.skin) <= set(REGIONS) and acc.skin
    assert all(0.0 <= c <= 1.0 for c in acc.rgb)
    if acc.texture is not None:
        assert acc.texture.dtype == np.uint8 and acc.texture.ndim == 3 and acc.uv.shape == (len(acc.vertices), 2)
        assert acc.uv.min() >= -1e-6 and acc.uv.max() <= 1 + 1e-6
    lo, hi = mesh.vertices.min(0) - 0.25, mesh.vertices.max(0) + 0.25
    assert (acc.vertices >= lo).all() and (acc.vertices <= hi).all(), acc.name
    assert np.isfinite(acc.vertices).all()


@pytest.mark.slow
def test_many_looks_build_valid_accessories_on_adult_and_child(adult_mesh, child_mesh):
    names = set()
    for mesh, ages in ((adult_mesh, (35, 75)), (child_mesh, (7,))):
        for s in range(24):
            look = sample_look(s, age_years=ages[s % len(ages)], femininity=(s % 3) / 2)
            accs = accessories(look, mesh)
            for a in accs:
                _check(a, mesh)
                names.add(a.name)
            hair = sum(len(a.faces) for a in accs if a.name.startswith("hair"))
            assert hair < 3000
            assert sum(len(a.faces) for a in accs) < 9000
    assert {"hair", "shoe_left", "shoe_right"} <= names


def test_accessories_are_deterministic(adult_mesh):
    look = sample_look(9)
    a, b = accessories(look, adult_mesh), accessories(look, adult_mesh)
    assert [x.name for x in a] == [x.name for x in b]
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.vertices, y.vertices) and np.array_equal(x.faces, y.faces)


@pytest.mark.parametrize("style", [s for s in HAIR_STYLES])
def test_every_hair_style_sits_on_the_head_under_3k_triangles(adult_mesh, style):
    look = sample_look(3)
    look = dataclasses.replace(look, hair=Hair(style=style, rgb=(0.2, 0.1, 0.05), length=0.25, volume=0.015,
                                               seed=4), headwear=Headwear())
    hair = [a for a in accessories(look, adult_mesh) if a.name.startswith("hair")]
    if style in ("bald", "buzz"):
        assert hair == []  # painted on the scalp only
        return
    assert hair and sum(len(a.faces) for a in hair) < 3000
    head = Head(adult_mesh)
    cap = [a for a in hair if a.name == "hair"]
    if cap:
        v = cap[0].vertices.astype(np.float64)
        d = v - head.centre
        r = np.linalg.norm(d, axis=1)
        th = np.arccos(np.clip(d[:, 2] / r, -1, 1))
        ph = np.arctan2(d[:, 1], d[:, 0])
        above = r - head.map.radius(th, ph)
        assert above.min() > -0.002 and np.median(above) > 0.002  # on, not inside, the scalp
        assert v[:, 2].max() > adult_mesh.landmarks["head_top"][2]
    if style in ("long", "braids", "ponytail"):
        low = min(a.vertices[:, 2].min() for a in hair)
        assert low < adult_mesh.landmarks["chin"][2] - 0.05  # hangs below the head
        back = np.concatenate([a.vertices for a in hair if a.name != "hair"])
        assert back[:, 0].mean() < adult_mesh.landmarks["nose"][0] - 0.1  # behind the face


@pytest.mark.parametrize("kind", [k for k in HEADWEAR if k != "none"])
def test_headwear_covers_the_head_and_caps_face_their_visor(adult_mesh, kind):
    look = dataclasses.replace(sample_look(3), headwear=Headwear(kind=kind, rgb=(0.5, 0.2, 0.2)))
    accs = accessories(look, adult_mesh)
    lm = adult_mesh.landmarks
    hat = [a for a in accs if a.name in ("cap", "beanie", "hat", "headscarf")]
    assert len(hat) == 1
    assert hat[0].vertices[:, 2].max() > lm["head_top"][2]
    if kind in ("cap", "cap_back"):
        visor = next(a for a in accs if a.name == "visor")
        ahead = visor.vertices[:, 0].mean() > lm["nose"][0] - 0.02
        assert ahead == (kind == "cap")


def test_bags_sit_where_bags_are_carried(adult_mesh):
    m = adult_mesh
    lm = m.landmarks
    base = sample_look(3)
    pack = accessories(dataclasses.replace(base, bag=Bag("backpack", (0.1, 0.1, 0.4), (0.1, 0.1, 0.1))), m)
    body = next(a for a in pack if a.name == "backpack")
    torso = m.vertices[m.region_mask("upper_back", "chest")]
    assert body.vertices[:, 0].max() < torso[:, 0].min() + 0.05  # behind the back
    straps = np.concatenate([a.vertices for a in pack if a.name == "backpack_strap"])
    assert straps[:, 2].max() > lm["left_shoulder"][2]  # over the shoulders
    assert straps[:, 0].max() > lm["neck"][0] + 0.06  # and down the front
    bag = accessories(dataclasses.replace(base, bag=Bag("shoulder_bag", (0.3, 0.2, 0.1), (0.1, 0.1, 0.1),
                                                        side="right")), m)
    b = next(a for a in bag if a.name == "shoulder_bag")
    assert b.vertices[:, 1].mean() < -0.1 and abs(b.vertices[:, 2].mean() - lm["right_hip"][2]) < 0.15


def test_shoes_enclose_the_toes_and_skirts_flare(adult_mesh):
    m = adult_mesh
    look = sample_look(6, age_years=30, femininity=1.0)
    accs = {a.name: a for a in accessories(look, m)}
    for side in ("left", "right"):
        shoe = accs[f"shoe_{side}"].vertices
        toes = m.vertices[m.region_mask(f"{side}_foot")]
        assert shoe[:, 0].max() > toes[:, 0].max() and shoe[:, 0].min() < toes[:, 0].min() + 0.01
    assert look.bottom.kind == "skirt"
    skirt = accs["skirt"].vertices
    hips = m.vertices[m.region_mask("pelvis", "left_thigh", "right_thigh", "left_shin", "right_shin")]
    hem = skirt[skirt[:, 2] < skirt[:, 2].min() + 0.01]
    assert np.ptp(hem[:, 1]) > np.ptp(hips[np.abs(hips[:, 2] - hem[:, 2].mean()) < 0.03][:, 1])


def test_trousers_hang_loose_around_each_leg(adult_mesh):
    m = adult_mesh
    look = sample_look(3)
    look = dataclasses.replace(look, bottom=dataclasses.replace(look.bottom, kind="trousers", length=1.0))
    legs = {a.name: a for a in accessories(look, m) if a.name.startswith("trouser_")}
    assert set(legs) == {"trouser_left", "trouser_right"}
    zk = m.landmarks["left_knee"][2]
    for side, sign in (("left", 1), ("right", -1)):
        tube = legs[f"trouser_{side}"].vertices
        leg = m.vertices[m.region_mask(f"{side}_shin", f"{side}_thigh")]
        assert np.sign(tube[:, 1].mean()) == sign
        near = lambda p: p[np.abs(p[:, 2] - (zk - 0.15)) < 0.02]  # noqa: E731
        assert np.ptp(near(tube)[:, 0]) > np.ptp(near(leg)[:, 0]) + 0.015  # wider than the calf
