"""Photos, light and camera effects: labels never change, effects are deterministic and off at zero, the photo
set is complete and listed, bad photo folders are refused with a clear error."""

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest

from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.validate import validate_dataset
from simgen.cli import main as simgen_main
from simgen.generate.job import run_render
from simgen.render.effects import CameraEffects, apply_effects, motion_blur
from simgen.scene.photos import PhotoSetError, load_photo_set, read_photo, read_sources, resolve_dir
from simgen.scene.scenario_config import SCENES_DIR, load_scenario

PHOTOS = SCENES_DIR / "assets" / "photos"
TINY = [
    "render.width=96",
    "render.height=72",
    "shards=1",
    "episodes_per_shard=2",
    "frames_per_episode=2",
    "actors.count=[1, 2]",
    "camera.distance_m=[3, 7]",
    "labels.min_visible_pixels=10",
    "labels.min_visible_joints=3",
]
OFF = [
    "environment.backgrounds_dir=null",
    "lighting.enabled=false",
    "sensor.noise_std=[0, 0]",
    "sensor.shot_noise=[0, 0]",
    "sensor.blur_share=0",
    "sensor.exposure_time_s=[0, 0]",
    "sensor.exposure=[1, 1]",
    "sensor.white_balance=[0, 0]",
    "sensor.vignetting=[0, 0]",
    "sensor.gamma=[1, 1]",
    "sensor.tone=[0, 0]",
    "sensor.chromatic_aberration_px=[0, 0]",
    "sensor.downscale_share=0",
    "sensor.recompress_share=0",
]
LABELS = ("persons/joints_2d", "persons/joints_3d_cam", "persons/bbox", "persons/bbox_full", "persons/joint_occluded",
          "persons/joint_self_occluded", "persons/joint_in_frame", "persons/body_orientation", "persons/track_id",
          "persons/frame", "frames/K", "frames/cam_to_world")


def _labels(out: Path) -> dict[str, bytes]:
    with h5py.File(out / "shards" / "000000.h5") as f:
        return {k: f[k][()].tobytes() for k in LABELS}


def _images(out: Path) -> list[bytes]:
    with h5py.File(out / "shards" / "000000.h5") as f:
        return [bytes(f["frames/image"][i]) for i in range(len(f["frames/image"]))]


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["circle", "c01"])
def test_labels_are_byte_identical_with_and_without_photos_and_effects(tmp_path, scenario):
    on = tmp_path / "on"
    off = tmp_path / "off"
    extra = ["environment.photo_modes={backdrop: 0.5, world: 0.5}", "environment.background_share=1.0"]
    run_render(load_scenario(scenario, TINY + extra), 11, on, quiet=True)
    run_render(load_scenario(scenario, TINY + OFF), 11, off, quiet=True)
    assert _labels(on) == _labels(off)
    assert _images(on) != _images(off)
    validate_dataset(on)
    names = DatasetReader(on).read_field("frames/background")
    assert len(names) == 4 and all(names), "every frame of the photo scenes records its photo"
    assert all((PHOTOS / n).is_file() for n in names), "frames/background names files of the set"
    assert set(DatasetReader(off).read_field("frames/background")) == {""}


def test_backdrop_puts_people_on_the_photo(tmp_path):
    out = tmp_path / "bd"
    sets = TINY + ["environment.photo_modes={backdrop: 1.0}", "environment.background_share=1.0",
                   "episodes_per_shard=1", "frames_per_episode=1"] + OFF[1:]
    run_render(load_scenario("circle", sets + ["environment.backgrounds_dir=assets/photos"]), 4, out, quiet=True)
    r = DatasetReader(out)
    (name,) = set(r.read_field("frames/background"))
    assert name.startswith(("panorama/", "single/"))
    img = r.frame_image(0, 0).astype(float)
    photo = read_photo(load_photo_set("assets/photos"), name)
    # the sky rows are the photo (scaled), not a rendered gradient: strong local detail, like the photo's
    assert np.abs(np.diff(img[:10], axis=1)).mean() > 0.5 * np.abs(np.diff(photo[: photo.shape[0] // 8].astype(float),
                                                                              axis=1)).mean()


def test_every_photo_of_the_set_is_listed_in_sources():
    listed = read_sources(PHOTOS / "SOURCES.md")
    files = {str(p.relative_to(PHOTOS)) for p in PHOTOS.rglob("*") if p.suffix.lower() in (".jpg", ".jpeg", ".png")}
    assert files == set(listed), (sorted(files - set(listed))[:5], sorted(set(listed) - files)[:5])
    text = (PHOTOS / "SOURCES.md").read_text()
    allowed = ("CC0-1.0", "CC-BY-3.0", "CC-BY-4.0", "CC-BY-SA-4.0", "GPL-2+", "LGPL-2.1+", "LGPL-3")
    for line in text.splitlines():
        if line.startswith("| `"):
            assert line.rstrip(" |").split("|")[-1].strip().split(" ")[0] in allowed, line
    s = load_photo_set(str(PHOTOS))
    assert len(s.backgrounds) >= 150 and all(s.textures[k] for k in ("road", "sidewalk", "ground", "facade"))
    assert s.skies and sum(p.stat().st_size for p in PHOTOS.rglob("*")) < 25e6
    assert all(0.0 <= s.horizon(b) <= 1.0 for b in s.backgrounds)


def _frame(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.zeros((48, 64, 3), np.uint8)
    img[:, 32:] = 200
    img[10:30, 10:20] = rng.integers(0, 255, (20, 10, 3))
    return img


EFFECTS = {
    "defocus_sigma": 1.2,
    "exposure": 1.3,
    "white_balance": 0.1,
    "vignetting": 0.4,
    "shot_noise": 0.8,
    "read_noise": 4.0,
    "gamma": 1.2,
    "tone": 0.3,
    "chromatic_px": 1.0,
    "downscale": 0.5,
    "recompress_quality": 30,
}


@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_each_effect_is_deterministic_and_off_at_zero(name):
    img = _frame()
    off = apply_effects(img, CameraEffects())
    np.testing.assert_array_equal(off, img)  # every effect at its neutral value: the frame is unchanged
    fx = dataclasses.replace(CameraEffects(seed=3), **{name: EFFECTS[name]})
    a, b = apply_effects(img, fx), apply_effects(img, fx)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, img), f"{name} changes the frame"


def test_motion_blur_follows_the_motion_and_is_off_without_it():
    img = np.zeros((40, 60, 3), np.uint8)
    img[:, 30] = 255  # a vertical line
    flow = np.zeros((40, 60, 2), np.float32)
    flow[..., 0] = 200.0  # 200 px/s to the right
    fx = CameraEffects(exposure_time_s=0.02)  # 4 px of blur
    out = apply_effects(img, fx, flow)
    assert (out[20, 27:34, 0] > 0).sum() >= 4 and out[20, 30, 0] < 255, "the line smears along x"
    np.testing.assert_array_equal(out[:, :20], 0)
    np.testing.assert_array_equal(apply_effects(img, CameraEffects(), flow), img)  # shutter 0: no blur
    vertical = np.zeros_like(flow)
    vertical[..., 1] = 200.0
    np.testing.assert_array_equal(motion_blur(img, vertical * 0.02)[:, 30], img[:, 30])  # along the line: same


def test_effects_draws_are_seeded(tmp_path):
    from simgen.generate.plan import plan_episode

    cfg = load_scenario("circle", TINY)
    a, b = plan_episode(cfg, 5, 0, 0), plan_episode(cfg, 5, 0, 0)
    assert a.sensor == b.sensor and a.background_names == b.background_names
    assert plan_episode(cfg, 6, 0, 0).sensor != a.sensor


def test_bad_photo_folders_are_refused_before_rendering(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("no images here")
    out = tmp_path / "out"
    args = ["render", "--scenario", "circle", "--out", str(out), "--quiet"] + [a for kv in TINY for a in ("--set", kv)]
    assert simgen_main(args + ["--set", f"environment.backgrounds_dir={empty}"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"no .jpg/.png images in {empty}" in err[0]
    assert not out.exists(), "refused before anything is written"
    assert simgen_main(args + ["--set", f"environment.backgrounds_dir={tmp_path / 'nowhere'}"]) == 1
    assert "folder not found" in capsys.readouterr().err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "broken.jpg").write_bytes(b"not a jpeg")
    with pytest.raises(PhotoSetError) as e:
        read_photo(load_photo_set(str(bad)), "broken.jpg")
    assert "broken.jpg" in str(e.value) and "\n" not in str(e.value)
    assert resolve_dir("assets/photos") == PHOTOS


@pytest.mark.slow
def test_old_datasets_without_the_field_still_read(tmp_path):
    out = tmp_path / "old"
    run_render(load_scenario("circle", TINY + OFF + ["episodes_per_shard=1", "frames_per_episode=1"]), 2, out,
               quiet=True)
    shard = out / "shards" / "000000.h5"
    with h5py.File(shard, "a") as f:
        del f["frames/background"]
    r = DatasetReader(out)
    assert r.read_field("frames/background").tolist() == [""] and r.record(0)["frames/background"] == ""
    validate_dataset(out, check_checksums=False)
