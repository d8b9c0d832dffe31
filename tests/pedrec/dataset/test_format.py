"""Writer/reader round trip and the writer's guarantees (atomic shards, checks, determinism)."""

import json

import numpy as np
import pytest

from pedrec.dataset.fields import FIELDS, markdown_table
from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.testing import make_dataset, make_record
from pedrec.dataset.writer import ShardWriter, completed_shards, sha256_file, write_manifest
from pedrec.geometry import direction_to_angles, intrinsics_from_fovy
from tests.conftest import REPO_ROOT


def test_round_trip(tmp_path):
    yaws = np.arange(12) * 30.0
    root = make_dataset(tmp_path / "ds", frames=6, persons_per_frame=2, shards=2, yaws=yaws, seed=3)
    r = DatasetReader(root, verify_checksums=True)
    assert len(r) == 12 and r.num_frames == 6 and len(r.shards) == 2
    manifest = json.loads((root / "manifest.json").read_text())
    assert manifest["schema_version"] == "1.0"
    assert manifest["totals"] == {"frames": 6, "records": 12}
    assert manifest["actions"] == ["walk", "stand"]
    assert {"name", "frames", "records", "sha256"} <= set(manifest["shards"][0])
    for key in ("generator", "created", "config", "seeds", "render"):
        assert key in manifest
    # body phi = 270 (facing the camera) + yaw, in record order across shards
    phi = r.read_field("persons/body_orientation")[:, 1]
    np.testing.assert_allclose(phi, (270 + yaws) % 360, atol=1e-3)
    assert r.read_field("persons/frame").tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    s = r.sample(7)
    assert s.key == "shards/000001.h5:1" and s.action == "stand"
    assert s.has_3d and s.has_2d and s.has_body_phi and s.has_head_theta
    np.testing.assert_allclose(s.joints_3d[17], 0, atol=1e-6)
    img = s.load_image()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    # the image shows a dot at a joint of this record
    u, v = s.joints_2d[0]
    assert img[int(v), int(u)].max() > 100
    rec = r.record(7)
    assert rec["frames/K"].shape == (3, 3) and int(rec["frames/width"]) == 160
    with pytest.raises(IndexError, match="out of range"):
        r.record(12)


def test_deterministic_bytes(tmp_path):
    a = make_dataset(tmp_path / "a", seed=5)
    b = make_dataset(tmp_path / "b", seed=5)
    sa = [s.sha256 for s in completed_shards(a)]
    sb = [s.sha256 for s in completed_shards(b)]
    assert sa == sb and len(sa) == 2


def _record():
    K = intrinsics_from_fovy(64, 48, 60.0)
    return K, make_record(10.0, np.array([0.0, 0.0, 4000.0]), K, 64, 48)


def test_writer_rejects_bad_fields_and_leaves_nothing(tmp_path):
    K, rec = _record()
    with pytest.raises(ValueError, match=r"persons/joints_2d must have shape \(26, 2\)"):
        with ShardWriter(tmp_path, 0) as w:
            f = w.add_frame(image=b"\x89PNG", width=64, height=48, K=K, cam_to_world=np.eye(4), scene_id=0,
                            frame_index=0)
            bad = dict(rec, joints_2d=np.zeros((17, 2)))
            w.add_person(frame=f, track_id=0, action=0, body_id=0, appearance_id=0, body_height=1.7, **bad)
    assert not list(tmp_path.rglob("*.h5*")) and not list(tmp_path.rglob("*.json"))
    with ShardWriter(tmp_path, 1) as w:
        with pytest.raises(KeyError, match="missing person field"):
            w.add_person(frame=0, track_id=0)
        with pytest.raises(KeyError, match="missing frame field frames/K"):
            w.add_frame(image=b"x", width=64, height=48)
        with pytest.raises(KeyError, match="unknown frame field"):
            w.add_frame(image=b"x", width=64, height=48, K=K, cam_to_world=np.eye(4), scene_id=0, frame_index=0,
                        colour=1)
        w.abort()
    assert not list(tmp_path.rglob("*.h5*"))


def test_incomplete_shard_is_ignored(tmp_path):
    root = make_dataset(tmp_path / "ds")
    # a shard without sidecar (killed between rename and sidecar) does not count as written
    (root / "shards" / "000000.json").unlink()
    assert [s.name for s in completed_shards(root)] == ["shards/000001.h5"]
    m = write_manifest(root, generator="t", generator_version="0", config={}, seeds={})
    assert m["totals"]["records"] == 8


def test_orientation_labels_match_directions(tmp_path):
    r = DatasetReader(make_dataset(tmp_path / "ds", seed=9))
    for part in ("body", "head"):
        d = r.read_field(f"persons/{part}_dir")
        np.testing.assert_allclose(direction_to_angles(d), r.read_field(f"persons/{part}_orientation"), atol=1e-3)


def test_sha256_in_manifest(tmp_path):
    root = make_dataset(tmp_path / "ds")
    m = json.loads((root / "manifest.json").read_text())
    for s in m["shards"]:
        assert sha256_file(root / s["name"]) == s["sha256"]


def test_docs_list_every_field():
    doc = (REPO_ROOT / "docs" / "dataset_format.md").read_text()
    for f in FIELDS:
        assert f"`{f.name}`" in doc, f"docs/dataset_format.md does not document {f.name}"
    assert markdown_table() in doc, "docs/dataset_format.md field table is out of date (see fields.markdown_table)"
