from pathlib import Path

import pytest
import yaml

from pedrec.config import ConfigError
from pedrec.train.config import load_train_config
from pedrec.train.schedule import epoch_plans

REPO = Path(__file__).resolve().parents[3]


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data))
    return path


def test_errors_name_file_and_key(tmp_path):
    good = {"data": {"train": [{"path": "ds"}]}}
    cases = [
        ({**good, "stages": [{"name": "a", "taks": []}]}, "stages[0].taks"),
        ({**good, "stages": [{"tasks": ["joints_4d"]}]}, "stages[0]"),
        ({**good, "precision": "fp16"}, "precision"),
        ({**good, "channels_last": "maybe"}, "channels_last"),
        ({"data": {"train": [{"kind": "pedrec"}]}}, "data.train[0]"),
        ({"data": {"train": [{"path": "x", "weight": -1}]}}, "data.train[0].weight"),
        ({**good, "stages": [{"datasets": ["nope"]}]}, "stages[0].datasets"),
        ({**good, "model": {"input_height": 50}}, "model"),
        ({**good, "model": {"orientation_frame": "world"}}, "model.orientation_frame"),
        ({**good, "orientation_frame": "allocentric"}, "orientation_frame"),  # now model.orientation_frame
        ({"data": {"train": [{"kind": "h36m2", "path": "x"}]}}, "data.train[0].kind"),
        ({"data": {"train": [{"kind": "pedrec", "path": "x", "mebow": "m.json"}]}}, "data.train[0]"),
    ]
    for data, key in cases:
        path = _write(tmp_path / "c.yaml", data)
        with pytest.raises(ConfigError) as err:
            load_train_config(path)
        msg = str(err.value)
        assert msg.startswith(f"{path}: ") and f" {key}" in msg, msg


def test_set_indexes_lists_and_paths_resolve_next_to_the_config(tmp_path):
    (tmp_path / "sub").mkdir()
    path = _write(tmp_path / "sub" / "c.yaml", {"data": {"train": [{"path": "ds"}]}})
    cfg = load_train_config(path, ["data.train.0.path=other", "data.train.1.path=/abs/two", "data.train.1.weight=3"])
    assert cfg.data.train[0].path == str(tmp_path / "sub" / "other")
    assert cfg.data.train[1].path == "/abs/two" and cfg.data.train[1].weight == 3.0
    with pytest.raises(ConfigError, match="data.train.5: list index out of range"):
        load_train_config(path, ["data.train.5.path=x"])


def test_repo_configs_load_and_inherit():
    configs = sorted((REPO / "configs").glob("*.yaml"))
    names = {c.stem for c in configs}
    assert {"base", "stage1_2d", "stage2_3d", "stage3_visibility", "stage4_orientation", "quick_cpu",
            "paper_resnet50"} <= names
    loaded = {c.stem: load_train_config(c) for c in configs}
    assert [s.tasks for s in loaded["stage1_2d"].stages] == [["joints_2d"], ["joints_2d"]]
    assert loaded["stage4_orientation"].stages[1].tasks == ["joints_2d", "joints_3d", "visibility", "orientation"]
    assert loaded["stage2_3d"].init_checkpoint.endswith("stage1_2d/last.pt")
    # stage files change only what differs from base
    assert loaded["stage2_3d"].optim == loaded["base"].optim
    q = loaded["quick_cpu"]
    assert (q.model.backbone, q.precision, q.model.orientation_loss, q.channels_last) == (
        "resnet18", "auto", "bins_ce", "auto")
    for name, c in loaded.items():  # every config chooses per machine (pedrec.train.precision)
        assert (c.precision, c.channels_last) == ("auto", "auto"), name
    paper = loaded["paper_resnet50"]
    first = paper.stages[0]
    assert (first.cycles, first.frozen_epochs, first.unfrozen_epochs) == (5, 10, 5)
    assert (first.lr, first.backbone_lr, first.unfrozen_lr, paper.data.batch_size) == (4e-3, 2e-4, 4e-4, 48)
    assert len(paper.stages) == 8 and paper.total_epochs == 8 * 75
    plans = epoch_plans(paper.stages)
    assert [p.frozen for p in plans[:15]] == [True] * 10 + [False] * 5
    assert plans[15].cycle == 1 and plans[75].stage == paper.stages[1].name
