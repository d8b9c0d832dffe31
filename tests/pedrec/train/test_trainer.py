import json

import pytest
import torch

from pedrec.cli import main as pedrec_main
from pedrec.errors import InputError
from pedrec.nn import checkpoint as model_checkpoint
from pedrec.train.checkpoint import read_train_state
from pedrec.train.trainer import Trainer, train

STAGES = [{"name": "s", "frozen_epochs": 1, "unfrozen_epochs": 2, "lr": 2e-3, "backbone_lr": 1e-3,
           "unfrozen_lr": 2e-3}]


def _state(path):
    return read_train_state(path)


@pytest.mark.slow
def test_resume_gives_identical_weights(tiny_config, tmp_path):
    quiet = lambda *_: None  # noqa: E731
    cfg = tiny_config(stages=STAGES, data={"val": []})
    straight = train(cfg, tmp_path / "a", log=quiet)
    assert len(straight) == 3
    # interrupted after 2 epochs (in the middle of the unfrozen 1cycle), then resumed to the end
    train(tiny_config(stages=STAGES, data={"val": []}), tmp_path / "b", stop_after=2, log=quiet)
    mid = _state(tmp_path / "b" / "last.pt")
    assert mid["extra"]["epoch"] == 2 and mid["extra"]["scheduler"]["step_count"] == 2
    resumed = train(tiny_config(stages=STAGES, data={"val": []}), tmp_path / "b", resume=True, log=quiet)
    assert [h["epoch"] for h in resumed] == [0, 1, 2]
    a, b = _state(tmp_path / "a" / "last.pt"), _state(tmp_path / "b" / "last.pt")
    assert a["model_state"].keys() == b["model_state"].keys()
    for k in a["model_state"]:
        assert torch.equal(a["model_state"][k], b["model_state"][k]), k
    assert torch.equal(a["extra"]["loss"]["log_sigma"], b["extra"]["loss"]["log_sigma"])
    opt_a, opt_b = a["extra"]["optimizer"]["state"], b["extra"]["optimizer"]["state"]
    assert opt_a.keys() == opt_b.keys()
    for i in opt_a:
        assert torch.equal(opt_a[i]["exp_avg_sq"], opt_b[i]["exp_avg_sq"])
    assert [h["train"]["total"] for h in straight] == [h["train"]["total"] for h in resumed]
    # the frozen epoch left the backbone as initialised, the unfrozen ones moved it
    first = json.loads((tmp_path / "a" / "metrics.jsonl").read_text().splitlines()[0])
    assert first["frozen"] and first["peak_lrs"]["backbone_decay"] == 0.0


@pytest.mark.slow
def test_run_folder_protocol_metrics_and_tensorboard(tiny_config, tmp_path):
    out = tmp_path / "run"
    cfg = tiny_config(tensorboard=True, model={"orientation_frame": "allocentric"})
    hist = train(cfg, out, log=lambda *_: None)
    names = {p.name for p in out.iterdir()}
    assert {"config.yaml", "last.pt", "best.pt", "metrics.jsonl", "protocol.md", "tensorboard"} <= names
    assert any(p.name.startswith("events.out.tfevents") for p in (out / "tensorboard").iterdir())
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [r["epoch"] for r in rows] == [0, 1] and rows == json.loads(json.dumps(hist))
    val = rows[-1]["val"]
    assert val["val/body_phi_n"] == 4 and 0.0 <= val["val/body_phi_mae"] <= 180.0
    assert val["val/mpjpe"] > 0 and 0.0 <= val["val/pck0_2"] <= 1.0
    text = (out / "protocol.md").read_text()
    assert text.startswith("# Training protocol: tiny")
    for needle in ("## Datasets", "| sim | pedrec |", "| 12 | 1 | 1 |", "## Schedule", "## Epochs",
                   "| all | 1 | frozen | 0-0 | yes | 0 | 0.001 |",
                   "| all | 1 | unfrozen | 1-1 | no | 0.0002 | 0.0004 |",
                   "orientation frame | allocentric", "val/body_phi_mae", f"{val['val/body_phi_mae']:.4g}"):
        assert needle in text, needle
    model, extra = model_checkpoint.load(out / "last.pt")
    assert model.config.orientation_frame == "allocentric"  # the frame travels with the weights
    assert model.config.input_width == 32 and set(extra["sigmas"]) == {"joints_2d", "joints_3d", "orientation",
                                                                       "visibility"}


def test_cli_train_with_set_and_stage_tasks(tiny_dataset, tmp_path):
    import yaml

    from .conftest import tiny_config_dict

    data = tiny_config_dict(tiny_dataset)
    data["data"]["train"][0]["path"] = "nowhere"
    data["stages"] = [{"name": "only2d", "tasks": ["joints_2d"], "frozen_epochs": 0, "unfrozen_epochs": 1}]
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    rc = pedrec_main(["train", "--config", str(path), "--set", f"data.train.0.path={tiny_dataset}",
                      "--out", str(out)])
    assert rc == 0
    row = json.loads((out / "metrics.jsonl").read_text())
    assert set(row["train"]) >= {"joints_2d", "total"}
    assert not {"joints_3d", "visibility", "orientation"} & set(row["train"])  # masked out by the stage
    assert pedrec_main(["train", "--config", str(path), "--out", str(tmp_path / "x")]) == 1  # missing dataset


@pytest.mark.slow
def test_init_loss_weights_carries_the_learnt_sigmas_across_a_warm_restart(tiny_config, tmp_path):
    quiet = lambda *_: None  # noqa: E731
    train(tiny_config(data={"val": []}), tmp_path / "a", log=quiet)
    learnt = _state(tmp_path / "a" / "last.pt")["extra"]["loss"]["log_sigma"]
    assert learnt.abs().max() > 0  # training moved them away from the fresh start (log sigma 0)
    init = str(tmp_path / "a" / "last.pt")
    carried = Trainer(tiny_config(data={"val": []}, init_checkpoint=init, init_loss_weights=True), tmp_path / "b",
                      log=quiet)
    assert torch.equal(carried.loss.log_sigma.detach(), learnt)
    fresh = Trainer(tiny_config(data={"val": []}, init_checkpoint=init), tmp_path / "c", log=quiet)
    assert torch.equal(fresh.loss.log_sigma.detach(), torch.zeros_like(learnt))  # the default: weights only
    # a weights-only model file has no loss to take them from
    model, _ = model_checkpoint.load(init)
    weights_only = model_checkpoint.save(tmp_path / "weights.pt", model, model.config, {})
    with pytest.raises(InputError, match=r"weights\.pt: init_loss_weights needs a training checkpoint"):
        Trainer(tiny_config(data={"val": []}, init_checkpoint=str(weights_only), init_loss_weights=True),
                tmp_path / "d", log=quiet)
    assert not (tmp_path / "d").exists()  # refused before the run folder is made
    with pytest.raises(ValueError, match="init_loss_weights: needs init_checkpoint"):
        tiny_config(init_loss_weights=True)
