import numpy as np
import pytest
import torch

from pedrec.dataset.reader import DatasetReader
from pedrec.geometry import allocentric_to_camera_phi, angular_error, camera_to_allocentric_phi, change_phi_frame
from pedrec.train.config import AugmentSettings, DataConfig, DatasetConfig
from pedrec.train.data import (
    MixSampler,
    TrainDataset,
    build_train_data,
    mask_tasks,
    plan_epoch,
    source_counts,
)
from pedrec.transforms.augment import to_model_frame


def test_source_counts_follow_weights_exactly():
    assert source_counts([100, 50, 10], [2.0, 1.0, 1.0], 1000).tolist() == [500, 250, 250]
    assert source_counts([100, 50, 10], [1.0, 0.0, 1.0], 7).tolist() == [4, 0, 3]
    assert source_counts([100, 0], [1.0, 5.0], 10).tolist() == [10, 0]  # an empty source gets nothing
    with pytest.raises(ValueError, match="positive weight"):
        source_counts([5, 5], [0.0, 0.0], 4)


def test_plan_mixing_proportions_coverage_and_determinism():
    sizes, weights = [30, 7], [3.0, 1.0]
    plan = plan_epoch(sizes, weights, 40, seed=1, epoch=0)
    assert plan.shape == (40, 2)
    assert np.bincount(plan[:, 0]).tolist() == [30, 10]
    # source 0 contributes each of its 30 samples once (a permutation); the small source repeats only after all
    assert sorted(plan[plan[:, 0] == 0, 1].tolist()) == list(range(30))
    small = plan[plan[:, 0] == 1, 1]
    assert set(small.tolist()) == set(range(7)) and np.bincount(small).max() == 2
    assert np.array_equal(plan, plan_epoch(sizes, weights, 40, seed=1, epoch=0))
    assert not np.array_equal(plan, plan_epoch(sizes, weights, 40, seed=1, epoch=1))
    assert not np.array_equal(plan, plan_epoch(sizes, weights, 40, seed=2, epoch=0))
    # consecutive epochs continue the per-source stream: two epochs of 15 from a source of 30 cover it once
    e0, e1 = (plan_epoch([30], [1.0], 15, seed=0, epoch=e)[:, 1] for e in (0, 1))
    assert sorted(np.concatenate([e0, e1]).tolist()) == list(range(30))


def test_ranks_split_the_same_plan():
    one = list(MixSampler([9, 4], 12, seed=3))
    ranks = [list(MixSampler([9, 4], 12, seed=3, rank=r, world=2)) for r in range(2)]
    assert len(ranks[0]) == len(ranks[1]) == 6
    assert sorted(ranks[0] + ranks[1]) == sorted(one)
    assert not set(ranks[0]) & set(ranks[1])


def _batches(loader, sampler, epoch):
    sampler.set_epoch(epoch, [1.0] * len(sampler.sizes))
    return [b for b in loader]


@pytest.mark.slow
def test_loader_is_deterministic_for_any_worker_count(tiny_dataset, tiny_dataset_b):
    def build(workers):
        cfg = DataConfig(train=[DatasetConfig(path=str(tiny_dataset), name="a"),
                                DatasetConfig(path=str(tiny_dataset_b), name="b", weight=1.0)],
                         epoch_size=8, batch_size=4, workers=workers)
        return build_train_data(cfg, (64, 32), AugmentSettings(), seed=7, orientation_frame="camera")

    d0, d2 = build(0), build(1)
    a, b = _batches(d0.loader, d0.sampler, 1), _batches(d2.loader, d2.sampler, 1)
    assert len(a) == len(b) == 2
    for x, y in zip(a, b, strict=True):
        assert x.keys() == y.keys()
        for k in x:
            assert torch.equal(x[k], y[k]), k
    assert not torch.equal(a[0]["image"], _batches(d0.loader, d0.sampler, 2)[0]["image"])
    assert a[0]["image"].shape == (4, 3, 64, 32) and a[0]["has_body_phi"].dtype == torch.bool
    assert set(torch.cat([x["source"] for x in a]).tolist()) == {0, 1}


def test_augmentation_depends_on_seed_epoch_and_slot(tiny_dataset):
    src = [DatasetReader(tiny_dataset)]
    ds = TrainDataset(src, (64, 32), AugmentSettings(flip_prob=0.5), seed=1)
    x = ds[(0, 3, 0, 2)]
    assert torch.equal(x["image"], ds[(0, 3, 0, 2)]["image"])
    others = [ds[(e, s, 0, 2)]["image"] for e, s in ((1, 3), (0, 4), (2, 9))]
    assert any(not torch.equal(x["image"], o) for o in others)


def test_allocentric_labels_round_trip(tiny_dataset):
    reader = DatasetReader(tiny_dataset)
    for i in range(len(reader)):
        s = reader.sample(i)
        allo, hip = to_model_frame(s, "allocentric")
        assert hip is not None and np.allclose(hip, s.env_position)
        expected = camera_to_allocentric_phi(s.body_orientation[1], s.env_position)
        assert allo.body_orientation[1] == pytest.approx(float(expected))
        assert allo.body_orientation[0] == pytest.approx(float(s.body_orientation[0]))  # theta unchanged
        back = allocentric_to_camera_phi(allo.head_orientation[1], hip)
        assert float(angular_error(back, s.head_orientation[1])) < 1e-3
        cam, _ = to_model_frame(s, "camera")
        assert cam is s
    # off-centre people differ from their camera label by the ray angle
    shifts = [angular_error(to_model_frame(reader.sample(i), "allocentric")[0].body_orientation[1],
                            reader.sample(i).body_orientation[1]) for i in range(len(reader))]
    assert max(shifts) > 1.0
    # the one conversion: to the model frame and back, identity within a frame, unknown frames refused
    s = reader.sample(0)
    phi, hip = s.body_orientation[1], s.env_position
    allo = change_phi_frame(phi, hip, "camera", "allocentric")
    assert allo == pytest.approx(float(camera_to_allocentric_phi(phi, hip)))
    assert change_phi_frame(allo, hip, "allocentric", "camera") == pytest.approx(float(phi), abs=1e-9)
    assert change_phi_frame(phi, hip, "camera", "camera") == pytest.approx(float(phi))
    with pytest.raises(ValueError, match="target frame must be one of camera, allocentric"):
        change_phi_frame(phi, hip, "camera", "world")


def test_mask_tasks_clears_only_disabled_flags():
    batch = {k: torch.ones(2, 26, dtype=torch.bool) for k in ("joints_2d_valid", "joints_3d_valid",
                                                               "visibility_supported")}
    batch |= {k: torch.ones(2, dtype=torch.bool) for k in ("has_body_theta", "has_body_phi", "has_head_theta",
                                                            "has_head_phi")}
    out = mask_tasks(batch, ["joints_2d", "orientation"])
    assert out["joints_2d_valid"].all() and out["has_head_phi"].all()
    assert not out["joints_3d_valid"].any() and not out["visibility_supported"].any()
    assert batch["joints_3d_valid"].all()  # input untouched


def test_precrop_cache_matches_full_image_crops(tiny_dataset):
    from pedrec.train.data import precrop
    from pedrec.transforms.augment import AugmentParams, encode_sample

    reader = DatasetReader(tiny_dataset)
    params = AugmentParams(scale=0.8, rotation_deg=0.0, flip=True)
    for i in (0, 5):
        s = reader.sample(i)
        moved, image = precrop(s, (64, 32), margin=1.6, min_scale=0.75)
        a = encode_sample(s, params, (64, 32))
        b = encode_sample(moved, params, (64, 32), image=image)
        for k in ("joints_3d", "body_orientation", "head_orientation"):
            np.testing.assert_allclose(a[k], b[k], atol=1e-5, err_msg=k)
        both = a["joints_2d_valid"] & b["joints_2d_valid"]
        assert (a["joints_2d_valid"] != b["joints_2d_valid"]).sum() <= 1  # a joint exactly on the crop border
        assert both.sum() >= 10
        np.testing.assert_allclose(a["joints_2d"][both], b["joints_2d"][both], atol=1e-4)
        assert np.abs(a["image"] - b["image"]).mean() < 0.1  # resampled once more: close, not identical


def test_cached_loader_is_deterministic_and_cache_independent(tiny_dataset):
    cfg = DataConfig(train=[DatasetConfig(path=str(tiny_dataset), name="a")], epoch_size=8, batch_size=4,
                     workers=0, cache_crops=3)  # smaller than the dataset: some samples cached, some not
    d = build_train_data(cfg, (64, 32), AugmentSettings(), seed=2, orientation_frame="camera")
    first = _batches(d.loader, d.sampler, 0)
    assert len(d.loader.dataset._crops) == 3
    again = _batches(d.loader, d.sampler, 0)  # now partly from the cache
    fresh = build_train_data(cfg, (64, 32), AugmentSettings(), seed=2, orientation_frame="camera")
    third = _batches(fresh.loader, fresh.sampler, 0)
    for x, y, z in zip(first, again, third, strict=True):
        assert torch.equal(x["image"], y["image"]) and torch.equal(x["image"], z["image"])


def test_photometric_augmentation_changes_only_the_image_and_keeps_the_crop_draws(tiny_dataset):
    from pedrec.transforms.photometric import PhotometricConfig

    src = [DatasetReader(tiny_dataset)]
    plain = TrainDataset(src, (64, 32), AugmentSettings(flip_prob=0.5), seed=4)
    photo = TrainDataset(src, (64, 32), AugmentSettings(flip_prob=0.5, photometric=PhotometricConfig(prob=1.0)),
                         seed=4)
    changed = 0
    for slot in range(6):
        a, b = plain[(0, slot, 0, slot % len(src[0]))], photo[(0, slot, 0, slot % len(src[0]))]
        for k in a:
            if k != "image":
                assert torch.equal(a[k], b[k]), k  # labels and the geometric draw are the same
        assert torch.equal(b["image"], photo[(0, slot, 0, slot % len(src[0]))]["image"])  # seeded
        changed += not torch.equal(a["image"], b["image"])
    assert changed == 6


def test_photometric_config_errors_name_the_dotted_key(tmp_path):
    from pedrec.config import ConfigError
    from pedrec.train.config import load_train_config

    cfg = tmp_path / "c.yaml"
    cfg.write_text("name: x\naugment:\n  photometric: {prob: 2.0}\n")
    with pytest.raises(ConfigError, match=r"augment\.photometric\.prob"):
        load_train_config(cfg)


def test_optional_missing_source_is_left_out_and_a_required_one_fails(tiny_dataset, tmp_path, capsys):
    gone = DatasetConfig(kind="coco", path=str(tmp_path / "no_coco.json"), name="coco", optional=True)
    cfg = DataConfig(train=[DatasetConfig(path=str(tiny_dataset), name="a"), gone], epoch_size=8, batch_size=4,
                     workers=0)
    d = build_train_data(cfg, (64, 32), AugmentSettings(), seed=2, orientation_frame="camera")
    assert d.names == ["a"] and len(d.sampler) == 8
    assert "optional source 'coco' left out (missing: path=" in capsys.readouterr().out
    only_gone = DataConfig(train=[gone], epoch_size=8, batch_size=4, workers=0)
    with pytest.raises(ValueError, match="every source is optional and missing"):
        build_train_data(only_gone, (64, 32), AugmentSettings(), seed=2, orientation_frame="camera")
    required = DataConfig(train=[DatasetConfig(kind="coco", path=str(tmp_path / "no_coco.json"), name="coco")],
                          epoch_size=8, batch_size=4, workers=0)
    with pytest.raises(Exception, match="no_coco.json"):
        build_train_data(required, (64, 32), AugmentSettings(), seed=2, orientation_frame="camera")
