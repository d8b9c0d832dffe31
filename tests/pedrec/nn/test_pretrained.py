"""pedrec.nn.pretrained: torchvision and Simple-Baselines weight files, loaded from disk with a report."""

from __future__ import annotations

import pytest
import torch
from torchvision import models

from pedrec.nn.config import ModelConfig
from pedrec.nn.model import build_model
from pedrec.nn.pretrained import load_pretrained


def test_torchvision_state_dict_fills_the_backbone(tmp_path, tiny_config, capsys):
    resnet = models.resnet18(weights=None)
    path = tmp_path / "resnet18-imagenet.pth"
    torch.save(resnet.state_dict(), path)
    model = build_model(ModelConfig(**{**tiny_config.to_dict(), "pretrained": str(path)}))
    printed = capsys.readouterr().out
    n_backbone = len([k for k in resnet.state_dict() if not k.startswith("fc.")])
    assert f"{n_backbone} tensors matched" in printed
    assert "unexpected (2): fc.weight, fc.bias" in printed
    torch.testing.assert_close(model.backbone.layer3[1].conv2.weight, resnet.layer3[1].conv2.weight)
    torch.testing.assert_close(model.backbone.bn1.running_var, resnet.bn1.running_var)
    report = load_pretrained(model, path)
    assert all(k.startswith(("deconv_shared.", "head_2d.deconv.", "head_3d.deconv.")) for k in report.missing)
    assert len(report.missing) > 0 and not report.shape_mismatch


def test_simple_baselines_checkpoint_fills_backbone_and_deconvs(tmp_path, tiny_config):
    c = tiny_config.deconv_channels
    resnet = models.resnet18(weights=None)
    sd = {f"module.{k}": v for k, v in resnet.state_dict().items() if not k.startswith("fc.")}
    g = torch.Generator().manual_seed(3)
    for i, (cin, cout) in zip((0, 3, 6), ((512, c), (c, c), (c, c)), strict=True):
        sd[f"module.deconv_layers.{i}.weight"] = torch.randn(cin, cout, 4, 4, generator=g)
        for k in ("weight", "bias", "running_mean", "running_var"):
            sd[f"module.deconv_layers.{i + 1}.{k}"] = torch.rand(cout, generator=g)
        sd[f"module.deconv_layers.{i + 1}.num_batches_tracked"] = torch.tensor(5)
    sd["module.final_layer.weight"] = torch.randn(17, c, 1, 1, generator=g)
    sd["module.final_layer.bias"] = torch.randn(17, generator=g)
    path = tmp_path / "pose_resnet_18_256x192.pth"
    torch.save({"state_dict": sd, "epoch": 140}, path)
    model = build_model(tiny_config)
    report = load_pretrained(model, path)
    assert report.missing == []
    assert sorted(report.unexpected) == ["final_layer.bias", "final_layer.weight"]
    torch.testing.assert_close(model.deconv_shared[0][0].weight, sd["module.deconv_layers.0.weight"])
    torch.testing.assert_close(model.deconv_shared[1][1].running_var, sd["module.deconv_layers.4.running_var"])
    torch.testing.assert_close(model.head_2d.deconv[0].weight, sd["module.deconv_layers.6.weight"])
    torch.testing.assert_close(model.head_3d.deconv[1].bias, sd["module.deconv_layers.7.bias"])
    torch.testing.assert_close(model.backbone.conv1.weight, resnet.conv1.weight)


def test_shape_mismatch_reported_and_bad_files_rejected(tmp_path, tiny_config):
    path = tmp_path / "resnet50.pth"
    torch.save(models.resnet50(weights=None).state_dict(), path)
    model = build_model(tiny_config)
    before = model.backbone.conv1.weight.clone()
    report = load_pretrained(model, path)
    assert report.shape_mismatch and "layer1.0.conv1.weight" in report.shape_mismatch[0]
    assert "shape mismatch" in report.summary()
    torch.testing.assert_close(model.backbone.conv1.weight, torch.as_tensor(torch.load(path)["conv1.weight"]))
    assert not torch.equal(before, model.backbone.conv1.weight)  # conv1 has the same shape in both
    with pytest.raises(FileNotFoundError, match="missing.pth"):
        load_pretrained(model, tmp_path / "missing.pth")
    junk = tmp_path / "junk.pth"
    junk.write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="junk.pth"):
        load_pretrained(model, junk)


def test_imagenet_keyword_loads_torchvisions_file_from_the_hub_cache(tmp_path, tiny_config, monkeypatch, capsys):
    """Offline: a state dict written where torchvision's weights API keeps resnet18's ImageNet file is loaded."""
    from torchvision.models import ResNet18_Weights

    from pedrec.nn.backbones.resnet import hub_cache_path, imagenet_file

    monkeypatch.setenv("TORCH_HOME", str(tmp_path / "torch_home"))
    expected = tmp_path / "torch_home" / "hub" / "checkpoints" / "resnet18-f37072fd.pth"
    assert hub_cache_path(ResNet18_Weights.IMAGENET1K_V1.url) == expected
    with pytest.raises(FileNotFoundError, match="resnet18-f37072fd.pth"):
        imagenet_file("resnet18", download=False)
    resnet = models.resnet18(weights=None)
    torch.nn.init.constant_(resnet.layer2[0].conv1.weight, 0.125)
    expected.parent.mkdir(parents=True)
    torch.save(resnet.state_dict(), expected)
    assert imagenet_file("resnet18") == expected
    model = build_model(ModelConfig(**{**tiny_config.to_dict(), "pretrained": "imagenet"}))
    assert f"pretrained weights from {expected}" in capsys.readouterr().out
    torch.testing.assert_close(model.backbone.layer2[0].conv1.weight, resnet.layer2[0].conv1.weight)


def test_imagenet_keyword_offline_without_the_file_is_one_clear_error(tmp_path, tiny_config, monkeypatch):
    from pedrec.nn.backbones import resnet

    def offline(*args, **kwargs):
        raise OSError("[Errno -3] Temporary failure in name resolution")

    monkeypatch.setenv("TORCH_HOME", str(tmp_path / "empty_home"))
    monkeypatch.setattr(resnet.torch.hub, "download_url_to_file", offline)
    with pytest.raises(FileNotFoundError) as err:
        build_model(ModelConfig(**{**tiny_config.to_dict(), "pretrained": "imagenet"}))
    msg = str(err.value)
    assert "\n" not in msg and "resnet18-f37072fd.pth" in msg and "could not be downloaded" in msg
    assert "name resolution" in msg
