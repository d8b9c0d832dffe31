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


def test_atomic_dir_appears_only_when_complete(tmp_path):
    from pedrec.atomic import atomic_dir

    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError), atomic_dir(out) as work:
        (work / "one.json").write_text("1")
        raise RuntimeError("the second input is undecodable")
    assert not (tmp_path / "a").exists() and list(tmp_path.iterdir()) == []  # nothing, not even a temporary
    with atomic_dir(out) as work:
        (work / "one.json").write_text("1")
        assert not out.exists()
    assert (out / "one.json").read_text() == "1"
    # into an existing folder: new files replace those of the same name, the others stay; a failure changes nothing
    (out / "old.txt").write_text("old")
    with atomic_dir(out) as work:
        (work / "one.json").write_text("2")
    assert (out / "one.json").read_text() == "2" and (out / "old.txt").read_text() == "old"
    with pytest.raises(ValueError), atomic_dir(out) as work:
        (work / "one.json").write_text("3")
        raise ValueError("bad")
    assert sorted(p.name for p in out.iterdir()) == ["old.txt", "one.json"] and (out / "one.json").read_text() == "2"
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]


def test_output_paths_are_checked_before_work(tmp_path):
    from pedrec.atomic import check_output_dir, check_output_file
    from pedrec.errors import InputError

    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    with pytest.raises(InputError, match="file.txt: is an existing file, expected a folder for the run folder"):
        check_output_dir(blocker, "run folder")
    with pytest.raises(InputError, match="file.txt: is a file, so the output folder .* cannot be created"):
        check_output_dir(blocker / "sub" / "out")
    with pytest.raises(InputError, match="is a folder, expected a file name for the image"):
        check_output_file(tmp_path, "image")
    with pytest.raises(InputError, match="file.txt: is a file"):
        check_output_file(blocker / "x.png")
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # a check creates nothing
    assert check_output_file(tmp_path / "new" / "x.png") == tmp_path / "new" / "x.png"
