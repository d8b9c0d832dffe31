"""ONNX export (pedrec.export and `pedrec export`): onnxruntime matches PyTorch within 1e-4."""

from __future__ import annotations

import onnx
import torch

from pedrec.cli import main
from pedrec.export import OUTPUT_NAMES, compare_onnx, export_onnx, run_onnx
from pedrec.nn import checkpoint
from pedrec.nn.model import PedRecNet


def _trained_a_little(config) -> PedRecNet:
    # Non-default BN statistics so the eval-mode export is checked with real running stats.
    model = PedRecNet(config).train()
    with torch.no_grad():
        model(torch.randn(4, 3, 64, 64) * 2 + 0.5)
    return model.eval()


def test_onnx_matches_pytorch_with_dynamic_batch(tmp_path, tiny_config):
    model = _trained_a_little(tiny_config)
    path = export_onnx(model, tmp_path / "m.onnx", batch_size=1)
    onnx.checker.check_model(str(path))
    assert [o.name for o in onnx.load(str(path)).graph.output] == list(OUTPUT_NAMES)
    images = torch.randn(3, 3, 64, 64, generator=torch.Generator().manual_seed(1))
    diffs = compare_onnx(model, path, images)
    assert set(diffs) == set(OUTPUT_NAMES)
    assert max(diffs.values()) < 1e-4, diffs
    got = run_onnx(path, images.numpy())
    assert got["joints_3d"].shape == (3, 26, 3) and got["orientation"].shape == (3, 2, 2)


def test_export_command(tmp_path, tiny_config, capsys):
    model = _trained_a_little(tiny_config)
    ck = checkpoint.save(tmp_path / "ck.pt", model, tiny_config)
    out = tmp_path / "model.onnx"
    assert main(["export", str(ck), "--onnx", str(out), "--batch", "2"]) == 0
    printed = capsys.readouterr().out
    assert out.is_file() and "max abs difference" in printed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ck.pt", "model.onnx"]
    assert main(["export", str(tmp_path / "missing.pt"), "--onnx", str(out)]) == 1
    assert "checkpoint not found" in capsys.readouterr().err
