import dataclasses

import mujoco
import numpy as np
import pytest

from simgen.humanoid.bodies.lofted.appearance import (
    Appearance,
    Garment,
    garment_texcoords,
    part_regions,
    sample_appearance,
)
from simgen.humanoid.bodies.lofted.loft import loft
from simgen.humanoid.bodies.lofted.params import BodyParams
from simgen.humanoid.frames import actor_geom_ids
from simgen.humanoid.mjcf import VISUAL_GROUP, build_model

P = "person/"


def test_500_seeds_give_at_least_400_distinct_appearances():
    sigs = {sample_appearance(s).signature() for s in range(500)}
    assert len(sigs) >= 400


def test_sampling_is_deterministic_and_covers_the_options():
    assert sample_appearance(3) == sample_appearance(3)
    apps = [sample_appearance(s) for s in range(300)]
    assert {a.hair_style for a in apps} == {"short", "long", "bun", "bald"}
    assert {a.shirt.pattern for a in apps} == {"plain", "stripes", "vstripes", "checks", "noise"}
    assert {a.sleeves for a in apps} == {"short", "long"} and {a.legwear for a in apps} == {"long", "shorts"}
    skin_brightness = np.array([np.mean(a.skin_rgb) for a in apps])
    assert skin_brightness.min() < 0.35 and skin_brightness.max() > 0.7  # dark to light skin


def test_validation_errors_name_the_field():
    with pytest.raises(ValueError, match="Garment.pattern"):
        Garment((0.1, 0.2, 0.3), pattern="paisley")
    with pytest.raises(ValueError, match="Appearance.skin_rgb"):
        Appearance(skin_rgb=(1.5, 0.0, 0.0))
    with pytest.raises(ValueError, match="Appearance.hair_style"):
        Appearance(hair_style="mohawk")


def test_regions_follow_sleeves_and_legwear():
    a = Appearance(sleeves="short", legwear="shorts")
    r = part_regions(a)
    assert r["forearm"] == "skin" and r["shin"] == "skin" and r["upper_arm"] == "shirt" and r["foot"] == "shoes"
    r = part_regions(dataclasses.replace(a, sleeves="long", legwear="long"))
    assert r["forearm"] == "shirt" and r["shin"] == "trousers"


def _material_rgb(model, geom_name):
    g = model.geom(f"{P}{geom_name}").id
    return model.mat_rgba[model.geom_matid[g]][:3]


def test_materials_carry_the_appearance_colours_and_textures():
    app = Appearance(
        skin_rgb=(0.8, 0.6, 0.5),
        hair_rgb=(0.1, 0.05, 0.02),
        shirt=Garment((0.9, 0.1, 0.1), (1.0, 1.0, 1.0), "stripes", 5),
        trousers=Garment((0.1, 0.2, 0.6)),
        sleeves="short",
    )
    model = build_model(appearance=app)
    np.testing.assert_allclose(_material_rgb(model, "vis_head"), app.skin_rgb, atol=1e-6)
    np.testing.assert_allclose(_material_rgb(model, "vis_left_forearm"), app.skin_rgb, atol=1e-6)
    np.testing.assert_allclose(_material_rgb(model, "vis_hair"), app.hair_rgb, atol=1e-6)
    np.testing.assert_allclose(_material_rgb(model, "vis_left_thigh"), app.trousers.rgb, atol=1e-6)
    shirt_mat = model.geom_matid[model.geom(f"{P}vis_chest").id]
    assert model.mat_texid[shirt_mat, mujoco.mjtTextureRole.mjTEXROLE_RGB] >= 0
    # stripes: u pinned to one checker column, v = rest height (m) * 5 repeats per metre
    mesh = model.geom_dataid[model.geom(f"{P}vis_chest").id]
    adr, num = model.mesh_texcoordadr[mesh], model.mesh_texcoordnum[mesh]
    uv = model.mesh_texcoord[adr : adr + num]
    np.testing.assert_allclose(uv[:, 0], 0.25)
    chest_top = 5.0 * 1.75 * (BodyParams().leg_ratio + BodyParams().torso_ratio)
    assert uv[:, 1].max() == pytest.approx(chest_top, rel=0.05)

    # every visual geom of the actor has a material
    assert np.all(model.geom_matid[actor_geom_ids(model, P, VISUAL_GROUP)] >= 0)
    bald = build_model(appearance=dataclasses.replace(app, hair_style="bald"))
    with pytest.raises(KeyError):
        bald.geom(f"{P}vis_hair")


def test_garment_texcoords_tile_a_whole_number_of_times_around():
    mesh = loft(np.array([(0.0, 0.1, 0.1, 0.0, 0.0), (0.5, 0.1, 0.1, 0.0, 0.0)]), n_around=16)
    checks = garment_texcoords(
        Garment((0, 0, 0), pattern="checks", repeat=10), mesh.vertices, mesh.texcoords[:, 0], 1.0
    )
    ring = checks[:17]  # the first ring, seam vertex duplicated
    assert ring[0, 0] == 0.0 and ring[-1, 0] == pytest.approx(round(np.pi * 0.2 * 10))  # perimeter 0.63 m
    np.testing.assert_allclose(checks[:, 1], (mesh.vertices[:, 2] + 1.0) * 10)
    vs = garment_texcoords(Garment((0, 0, 0), pattern="vstripes", repeat=10), mesh.vertices, mesh.texcoords[:, 0], 0.0)
    np.testing.assert_allclose(vs[:, 1], 0.25)
