"""`simgen validate` / validate_dataset catch each listed corruption and name shard, record, field."""

import json
import shutil

import h5py
import numpy as np
import pytest

from pedrec.dataset.testing import make_dataset
from pedrec.dataset.validate import ValidationError, validate_dataset
from pedrec.dataset.writer import sha256_file
from simgen.cli import main as simgen_main


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    return make_dataset(tmp_path_factory.mktemp("v") / "ds", frames=6, persons_per_frame=2, shards=2, seed=1)


@pytest.fixture()
def ds(pristine, tmp_path):
    dst = tmp_path / "ds"
    shutil.copytree(pristine, dst)
    return dst


def _edit(root, field, fn, shard=1, rehash=True):
    path = root / "shards" / f"{shard:06d}.h5"
    with h5py.File(path, "r+") as f:
        data = f[field][()]
        new = fn(data)
        del f[field]
        f.create_dataset(field, data=new)
    if rehash:
        m = json.loads((root / "manifest.json").read_text())
        m["shards"][shard]["sha256"] = sha256_file(path)
        (root / "manifest.json").write_text(json.dumps(m))


def _set(idx, value):
    def fn(a):
        a = a.copy()
        a[idx] = value
        return a

    return fn


def test_valid_dataset_passes(ds, capsys):
    s = validate_dataset(ds)
    assert (s.shards, s.frames, s.records) == (2, 6, 12)
    assert simgen_main(["validate", str(ds)]) == 0
    out = capsys.readouterr().out
    assert "valid PedRec dataset: 2 shards, 6 frames, 12 person-frames" in out and "\n" == out[-1]


CASES = [
    ("missing field", lambda r: _delete(r, "persons/head_dir"), "persons/head_dir", "missing field"),
    ("wrong shape", lambda r: _edit(r, "persons/joints_2d", lambda a: a[:, :17]), "persons/joints_2d", "shape"),
    ("wrong dtype", lambda r: _edit(r, "persons/bbox", lambda a: a.astype(np.float64)), "persons/bbox", "dtype"),
    ("nan", lambda r: _edit(r, "persons/joints_3d", _set((3, 5, 1), np.nan)), "persons/joints_3d", "NaN"),
    ("inf", lambda r: _edit(r, "frames/K", _set((1, 0, 2), np.inf)), "frames/K", "NaN or inf"),
    ("non-unit", lambda r: _edit(r, "persons/body_dir", _set((2,), [0.5, 0.0, 0.5])), "persons/body_dir", "unit"),
    ("angle range", lambda r: _edit(r, "persons/head_orientation", _set((4, 1), 361.0)),
     "persons/head_orientation", "out of range"),
    ("angle vs dir", lambda r: _edit(r, "persons/body_orientation", lambda a: _shift(a, 3, 1, 0.5)),
     "persons/body_orientation", "does not match"),
    ("2D vs projection", lambda r: _edit(r, "persons/joints_2d", lambda a: _shift(a, 1, (7, 0), 0.02)),
     "persons/joints_2d", "projection"),
    ("hip relative", lambda r: _edit(r, "persons/joints_3d", lambda a: _shift(a, 0, (4, 2), 1.0)),
     "persons/joints_3d", "hip_center"),
    ("frame index", lambda r: _edit(r, "persons/frame", _set(5, 99)), "persons/frame", "index outside"),
]


def _delete(root, field):
    path = root / "shards" / "000001.h5"
    with h5py.File(path, "r+") as f:
        del f[field]
    m = json.loads((root / "manifest.json").read_text())
    m["shards"][1]["sha256"] = sha256_file(path)
    (root / "manifest.json").write_text(json.dumps(m))


def _shift(a, rec, idx, delta):
    a = a.copy()
    a[rec][idx] += delta
    return a


@pytest.mark.parametrize("name,corrupt,field,message", CASES, ids=[c[0] for c in CASES])
def test_each_corruption_is_named(ds, name, corrupt, field, message, capsys):
    corrupt(ds)
    with pytest.raises(ValidationError, match=message) as info:
        validate_dataset(ds)
    assert info.value.shard == "shards/000001.h5"
    assert info.value.field == field
    assert simgen_main(["validate", str(ds)]) == 1
    err = capsys.readouterr().err
    assert "shards/000001.h5" in err and field in err


def test_record_index_is_reported(ds):
    _edit(ds, "persons/body_dir", _set((3,), [0.0, 0.0, 2.0]))
    with pytest.raises(ValidationError, match="shards/000001.h5, record 3, field persons/body_dir"):
        validate_dataset(ds)


def test_checksum_mismatch(ds):
    _edit(ds, "persons/track_id", _set(0, 7), rehash=False)
    with pytest.raises(ValidationError, match="sha256"):
        validate_dataset(ds)
    validate_dataset(ds, check_checksums=False)  # the content itself is still valid


def test_truncated_shard(ds):
    path = ds / "shards" / "000000.h5"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    m = json.loads((ds / "manifest.json").read_text())
    m["shards"][0]["sha256"] = sha256_file(path)
    (ds / "manifest.json").write_text(json.dumps(m))
    with pytest.raises(ValidationError, match="shards/000000.h5.*(truncated|unreadable)"):
        validate_dataset(ds)


def test_record_count_mismatch(ds):
    m = json.loads((ds / "manifest.json").read_text())
    m["shards"][0]["records"] += 1
    (ds / "manifest.json").write_text(json.dumps(m))
    with pytest.raises(ValidationError, match="manifest says"):
        validate_dataset(ds)


def test_missing_shard_file(ds):
    (ds / "shards" / "000001.h5").unlink()
    with pytest.raises(ValidationError, match="missing"):
        validate_dataset(ds)
