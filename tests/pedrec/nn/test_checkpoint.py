"""pedrec.nn.checkpoint: atomic save, weights-only load, generic extra."""

from __future__ import annotations

import collections

import pytest
import torch

from pedrec.nn import checkpoint
from pedrec.nn.config import ModelConfig
from pedrec.nn.model import PedRecNet


def test_round_trip_restores_weights_config_and_extra(tmp_path, tiny_config):
    cfg = ModelConfig(**{**tiny_config.to_dict(), "orientation_readout": "linear"})
    model = PedRecNet(cfg)
    opt = torch.optim.AdamW(model.head_2d.parameters(), lr=1e-3)  # small state: quick test
    x = torch.randn(2, 3, 64, 64)
    model(x).joints_2d.sum().backward()
    opt.step()
    extra = {"epoch": 3, "optimizer": opt.state_dict(), "rng": torch.get_rng_state(), "history": [0.5, 0.25]}
    path = checkpoint.save(tmp_path / "sub" / "ck.pt", model, cfg, extra)
    assert sorted(p.name for p in path.parent.iterdir()) == ["ck.pt"]  # no temporary file left behind
    loaded, got = checkpoint.load(path)
    assert loaded.config == cfg and not loaded.training
    model.eval()
    with torch.no_grad():
        a, b = model(x), loaded(x)
    for name in a._fields:
        torch.testing.assert_close(getattr(a, name), getattr(b, name), rtol=0, atol=0)
    assert got["epoch"] == 3 and got["history"] == [0.5, 0.25]
    torch.testing.assert_close(got["rng"], extra["rng"])
    opt2 = torch.optim.AdamW(loaded.head_2d.parameters(), lr=1e-3)
    opt2.load_state_dict(got["optimizer"])
    assert opt2.state_dict()["state"][0]["step"] == 1


def test_save_replaces_existing_file(tmp_path, tiny_config):
    path = tmp_path / "ck.pt"
    checkpoint.save(path, PedRecNet(tiny_config), tiny_config, {"epoch": 1})
    checkpoint.save(path, PedRecNet(tiny_config), tiny_config, {"epoch": 2})
    assert checkpoint.load(path)[1]["epoch"] == 2


class _Evil:
    def __reduce__(self):
        return (print, ("unpickled!",))


def test_load_refuses_pickled_objects_and_foreign_files(tmp_path, tiny_config):
    bad = tmp_path / "evil.pt"
    torch.save({"format": checkpoint.FORMAT, "version": 1, "extra": {"x": _Evil()}}, bad)
    with pytest.raises(ValueError, match="evil.pt"):
        checkpoint.load(bad)
    foreign = tmp_path / "foreign.pt"
    torch.save(collections.OrderedDict(w=torch.zeros(1)), foreign)
    with pytest.raises(ValueError, match="not a pedrec-checkpoint"):
        checkpoint.load(foreign)
    with pytest.raises(FileNotFoundError, match="nope.pt"):
        checkpoint.load(tmp_path / "nope.pt")
    other = PedRecNet(ModelConfig(**{**tiny_config.to_dict(), "deconv_channels": 8}))
    mismatch = tmp_path / "mismatch.pt"
    checkpoint.save(mismatch, other, tiny_config)  # weights of another width under this config
    with pytest.raises(ValueError, match="do not fit"):
        checkpoint.load(mismatch)


def test_save_rejects_values_weights_only_load_would_refuse(tmp_path, tiny_config):
    import numpy as np

    model = PedRecNet(tiny_config)
    with pytest.raises(TypeError, match=r"extra\['rng'\]\['numpy'\]: ndarray"):
        checkpoint.save(tmp_path / "ck.pt", model, tiny_config, {"rng": {"numpy": np.zeros(3)}})
    with pytest.raises(TypeError, match=r"extra\['history'\]\[0\]: float64"):
        checkpoint.save(tmp_path / "ck.pt", model, tiny_config, {"history": [np.float64(0.5)]})
    assert list(tmp_path.iterdir()) == []  # nothing written
    sched_opt = torch.optim.SGD(model.head_2d.parameters(), lr=0.1)
    sched = torch.optim.lr_scheduler.OneCycleLR(sched_opt, max_lr=0.1, total_steps=10)
    checkpoint.save(tmp_path / "ck.pt", model, tiny_config, {"scheduler": sched.state_dict()})
    assert checkpoint.load(tmp_path / "ck.pt")[1]["scheduler"]["total_steps"] == 10


def _save_legacy(path, model, cfg, extra):
    """A checkpoint as pedrec wrote it before orientation_frame was a model setting: the model config without
    the key, the frame (if any) somewhere in extra."""
    legacy_config = {k: v for k, v in cfg.to_dict().items() if k != "orientation_frame"}
    torch.save({"format": checkpoint.FORMAT, "version": 1, "model_config": legacy_config,
                "model_state": model.state_dict(), "extra": extra}, path)
    return path


def test_legacy_checkpoint_takes_its_orientation_frame_from_extra(tmp_path, tiny_config):
    model = PedRecNet(tiny_config).eval()
    train_config = {"seed": 0, "orientation_frame": "allocentric", "model": {"backbone": "resnet18"}}
    cases = [
        ({"config": train_config}, "allocentric"),  # pedrec.train's checkpoints: the TrainConfig dict
        ({"train_config": {"orientation_frame": "allocentric"}}, "allocentric"),
        ({"orientation_frame": "allocentric"}, "allocentric"),
        ({"config": {"seed": 0}, "epoch": 3}, "camera"),  # no frame recorded: the camera frame
    ]
    x = torch.randn(1, 3, 64, 64)
    with torch.no_grad():
        expected = model(x).orientation
    for i, (extra, frame) in enumerate(cases):
        loaded, got = checkpoint.load(_save_legacy(tmp_path / f"old{i}.pt", model, tiny_config, extra))
        assert loaded.config.orientation_frame == frame, extra
        assert loaded.config == ModelConfig(**{**tiny_config.to_dict(), "orientation_frame": frame})
        with torch.no_grad():
            torch.testing.assert_close(loaded(x).orientation, expected, rtol=0, atol=0)
    # the trainer config inside moves the frame to its model section, so --resume compares like with like
    got = checkpoint.read(tmp_path / "old0.pt")["extra"]["config"]
    assert "orientation_frame" not in got
    assert got["model"] == {"backbone": "resnet18", "orientation_frame": "allocentric"}
    # a frame the model does not know fails naming the file
    bad = _save_legacy(tmp_path / "bad.pt", model, tiny_config, {"orientation_frame": "world"})
    with pytest.raises(ValueError, match="bad.pt: bad model_config: orientation_frame must be one of"):
        checkpoint.load(bad)
    # a current checkpoint keeps its own frame whatever its extra says
    cfg = ModelConfig(**{**tiny_config.to_dict(), "orientation_frame": "allocentric"})
    new = checkpoint.save(tmp_path / "new.pt", PedRecNet(cfg), cfg, {"orientation_frame": "camera"})
    assert checkpoint.load(new)[0].config.orientation_frame == "allocentric"
