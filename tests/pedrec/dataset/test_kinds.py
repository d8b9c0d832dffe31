"""The dataset-kind registry: one meaning of a kind for `pedrec eval` specs, training configs and `simgen stats`."""

from __future__ import annotations

import json

import pytest

from pedrec.config import ConfigError, from_dict
from pedrec.dataset.kinds import KIND_NAMES, check_options, dataset_kind, open_kind
from pedrec.dataset.spec import open_samples, parse_spec
from pedrec.dataset.testing import make_dataset
from pedrec.train.config import DatasetConfig, TrainConfig

KNOWN = "known kinds: pedrec, coco, mebow, h36m, tud, real_persons"


def test_registry_names_every_kind_and_lists_them_for_an_unknown_one(tmp_path):
    assert KIND_NAMES == ("pedrec", "coco", "mebow", "h36m", "tud", "real_persons")
    with pytest.raises(ValueError, match=f"unknown dataset kind 'h37m'; {KNOWN}"):
        dataset_kind("h37m")
    with pytest.raises(ValueError, match=f"unknown dataset kind 'h37m'; {KNOWN}"):
        parse_spec(f"h37m:{tmp_path}/h36m")  # a spec's KIND: prefix
    with pytest.raises(ConfigError, match=r"data.train\[0\].kind: must be one of \['pedrec', 'coco', 'mebow'"):
        from_dict({"data": {"train": [{"kind": "h37m", "path": "x"}]}}, TrainConfig)
    with pytest.raises(ValueError, match=r"where: unknown option\(s\) \['fps'\] for kind 'tud' \(allowed: split\)"):
        check_options("tud", {"fps": "3"}, "where")
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['split'\] for kind 'pedrec' \(allowed: none\)"):
        open_kind("pedrec", tmp_path, options={"split": "train"})
    with pytest.raises(ValueError, match="cameras= goes with an image folder"):
        open_kind("h36m", tmp_path, options={"cameras": "c.pkl"})


def test_training_config_options_are_the_kinds_options():
    assert DatasetConfig(kind="coco", path="a.json", mebow="m.json").options() == {"mebow": "m.json"}
    assert DatasetConfig(kind="mebow", path="m.json", coco="a.json").options() == {"coco": "a.json"}
    assert DatasetConfig(kind="tud", path="t").options() == {"split": "train"}  # training's default split
    assert DatasetConfig(kind="h36m", path="x.npz", cameras="c.pkl").options() == {"cameras": "c.pkl",
                                                                                   "split": "train"}
    assert DatasetConfig(kind="pedrec", path="d").options() == {}
    with pytest.raises(ValueError, match=r"coco: not an option of kind 'coco' \(its options: mebow, "):
        DatasetConfig(kind="coco", path="a.json", coco="b.json").validate()


def test_train_and_eval_open_a_dataset_alike(tmp_path, shared_data):
    """A training source and the eval spec of the same data give the same samples (kind by kind)."""
    from pedrec.train.data import open_source

    ann = shared_data / "coco_sample" / "test_coco.json"
    mebow = tmp_path / "val_hoe.json"
    mebow.write_text(json.dumps({"785_442619": 0, "40083_198196": 90, "197388_531914": 355}))
    sim = make_dataset(tmp_path / "ds", frames=2, persons_per_frame=2, shards=1)
    persons = shared_data / "real_persons" / "persons.json"
    pairs = [
        ({"kind": "pedrec", "path": str(sim)}, str(sim)),
        ({"kind": "coco", "path": str(ann)}, f"coco:{ann}"),  # images default to the JSON's folder in both
        ({"kind": "coco", "path": str(ann), "mebow": str(mebow)}, f"coco:{ann}:{ann.parent},mebow={mebow}"),
        ({"kind": "mebow", "path": str(mebow), "coco": str(ann)}, f"mebow:{mebow},coco={ann}"),
        ({"kind": "real_persons", "path": str(persons)}, f"real_persons:{persons}"),
    ]
    for cfg, spec in pairs:
        train = open_source(from_dict(cfg, DatasetConfig))
        evaluated, _ = open_samples(spec)
        assert len(train) == len(evaluated) > 0, spec
        for i in range(len(train)):
            a, b = train[i], evaluated[i]
            assert (a.key, a.dataset, a.has_body_phi) == (b.key, b.dataset, b.has_body_phi), spec
            assert (a.body_orientation == b.body_orientation).all() and (a.bbox == b.bbox).all(), spec
    assert len(open_samples(f"mebow:{mebow},coco={ann}")[0]) == 3
