import json
import os

import numpy as np
import pytest

from pedrec.atomic import atomic_open, atomic_path, atomic_write, atomic_write_json


def test_atomic_write_replaces_and_keeps_usual_permissions(tmp_path):
    p = tmp_path / "sub" / "a.txt"
    atomic_write(p, "old")
    atomic_write(p, b"new")
    assert p.read_bytes() == b"new"
    umask = os.umask(0)
    os.umask(umask)
    assert p.stat().st_mode & 0o777 == 0o666 & ~umask
    atomic_write_json(tmp_path / "b.json", {"x": np.float32(1.5), "a": np.arange(2)})
    assert json.loads((tmp_path / "b.json").read_text()) == {"x": 1.5, "a": [0, 1]}
    assert sorted(f.name for f in tmp_path.rglob("*")) == ["a.txt", "b.json", "sub"]


def test_failed_write_leaves_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "c.bin"
    atomic_write(p, b"keep")
    with pytest.raises(RuntimeError):
        with atomic_open(p, "wb") as f:
            f.write(b"partial")
            raise RuntimeError("killed")
    assert p.read_bytes() == b"keep"
    with pytest.raises(ValueError):
        with atomic_path(tmp_path / "d.npz", suffix=".tmp.npz") as tmp:
            np.savez(tmp, a=np.zeros(3))
            raise ValueError("boom")
    assert sorted(f.name for f in tmp_path.iterdir()) == ["c.bin"]
    with pytest.raises(ValueError, match="for writing"):
        with atomic_open(p, "rb"):
            pass
