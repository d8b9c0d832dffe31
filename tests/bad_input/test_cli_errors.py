"""The error family and how both command lines print it: one line, exit code 1, --verbose for the detail; a bug
(any other exception) is not turned into a user error."""

from __future__ import annotations

import argparse
import pickle
import subprocess
import sys

import pytest

from pedrec.cli_common import CliError, run
from pedrec.config import ConfigError
from pedrec.dataset.validate import ValidationError
from pedrec.errors import InputError, full_detail, one_line
from simgen.mocap.errors import MocapParseError
from tests.bad_input.world import tiny_checkpoint
from tests.conftest import REPO_ROOT


def _module(exc: BaseException) -> type:
    """A fake subcommand module whose command raises `exc`."""

    class Module:
        @staticmethod
        def register(sub: argparse._SubParsersAction) -> None:
            p = sub.add_parser("boom")
            p.set_defaults(func=lambda args: (_ for _ in ()).throw(exc))

    return Module


def _run(monkeypatch, exc: BaseException, *argv: str) -> int:
    monkeypatch.setitem(sys.modules, "fake_boom_cmd", _module(exc))
    return run("tool", "test", ["fake_boom_cmd"], list(argv) or ["boom"])


@pytest.mark.parametrize("exc, line", [
    (InputError("x.json: entry 2: bbox width must be a finite number (got a string 'ten')", detail="more"),
     "tool boom: error: x.json: entry 2: bbox width must be a finite number (got a string 'ten')"),
    (PermissionError(13, "Permission denied", "/data/x.json"), "tool boom: error: /data/x.json: Permission denied"),
    (IsADirectoryError(21, "Is a directory", "out.png"), "tool boom: error: out.png: Is a directory"),
    (FileNotFoundError("ckpt.pt: checkpoint not found"), "tool boom: error: ckpt.pt: checkpoint not found"),
    (KeyError("shard.h5: missing field persons/bbox"), "tool boom: error: shard.h5: missing field persons/bbox"),
    (ValueError("a.h5: frame 0: not a decodable PNG/JPEG\nsecond line"), "tool boom: error: a.h5: frame 0: not a "
     "decodable PNG/JPEG"),
    (CliError("--device 'x': not a torch device"), "tool boom: error: --device 'x': not a torch device"),
])
def test_user_errors_are_one_line_with_exit_code_1(monkeypatch, capsys, exc, line):
    assert _run(monkeypatch, exc) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [line]


def test_verbose_adds_detail_and_traceback(monkeypatch, capsys):
    exc = InputError("w.pt: weights do not fit the config: 2 missing, 0 unexpected keys (first missing: a)",
                     detail="missing (2): a, b")
    assert _run(monkeypatch, exc, "boom", "--verbose") == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("tool boom: error: w.pt: weights do not fit")
    assert "missing (2): a, b" in err and any(ln.startswith("Traceback") for ln in err)
    assert _run(monkeypatch, exc, "--verbose", "boom") == 1  # before the subcommand too
    assert "missing (2): a, b" in capsys.readouterr().err


@pytest.mark.parametrize("exc", [TypeError("unsupported operand"), AttributeError("x"), IndexError("list index"),
                                 RuntimeError("kernel")])
def test_a_bug_is_not_dressed_as_a_user_error(monkeypatch, exc):
    with pytest.raises(type(exc)):
        _run(monkeypatch, exc)


def test_dataloader_worker_errors_become_the_workers_own_line():
    text = ("Caught InputError in DataLoader worker process 0.\nOriginal Traceback (most recent call last):\n"
            '  File "x.py", line 3, in f\n    raise InputError(msg)\n'
            "pedrec.errors.InputError: ds/shards/000000.h5: frame 0: not a decodable PNG/JPEG (9 bytes)\n")
    assert one_line(InputError(text)) == "ds/shards/000000.h5: frame 0: not a decodable PNG/JPEG (9 bytes)"
    assert "Original Traceback" in full_detail(InputError(text))


def test_the_family_survives_pickling_with_its_attributes():
    errors = [InputError("a.json: bad", detail="long", path="a.json"), ConfigError("c.yaml", "data.train", "bad"),
              ValidationError("s.h5", "persons/bbox", "negative", record=3), MocapParseError("m.bvh", 4, "bad"),
              CliError("--x: bad")]
    for e in errors:
        assert isinstance(e, InputError) and isinstance(e, ValueError)
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is type(e) and str(back) == str(e) and back.__dict__ == e.__dict__
    assert pickle.loads(pickle.dumps(errors[0])).detail == "long"


@pytest.mark.slow
def test_the_installed_entry_points_print_one_line(tmp_path):
    """Through the real entry points (a fresh interpreter): C libraries' own messages (ffmpeg, HDF5) and
    warnings do not reach stderr beside the error line."""
    video = tmp_path / "clip.mp4"
    video.write_bytes(bytes(range(256)) * 8)
    shard_ds = tmp_path / "ds"
    (shard_ds / "shards").mkdir(parents=True)
    (shard_ds / "shards" / "000000.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(200))
    (shard_ds / "manifest.json").write_text('{"schema_version": "1.0", "shards": [{"name": "shards/000000.h5", '
                                            '"frames": 1, "records": 1, "sha256": ""}]}')
    code = (
        "import pickle, os\n"
        "class P:\n    def __reduce__(self): return (os.system, ('true',))\n"
        f"open({str(tmp_path / 'x.pt')!r}, 'wb').write(pickle.dumps(P(), protocol=4))\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO_ROOT)
    boxes = tmp_path / "b.json"
    boxes.write_text('[{"image_id": 0, "bbox": [1, 2, 3, 4]}]')
    ckpt = tiny_checkpoint(tmp_path / "tiny.pt")
    runs = [
        (["pedrec.cli", "predict", str(video), "--checkpoint", str(ckpt), "--boxes", str(boxes),
          "--out", str(tmp_path / "o")], "pedrec predict: error: ", "clip.mp4: cannot open video"),
        (["pedrec.cli", "export", str(tmp_path / "x.pt"), "--onnx", str(tmp_path / "m.onnx")], "pedrec export: error: ",
         "(posix.system)"),
        (["simgen.cli", "show", str(shard_ds), "--index", "0", "--out", str(tmp_path / "s.png")],
         "simgen show: error: ", "000000.h5: cannot open shard"),
    ]
    for argv, prefix, part in runs:
        p = subprocess.run([sys.executable, "-m", *argv], capture_output=True, text=True, cwd=REPO_ROOT)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 1 and len(lines) == 1, p.stderr
        assert lines[0].startswith(prefix) and part in lines[0], lines[0]
