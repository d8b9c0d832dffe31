"""Export a PedRecNet to ONNX and check the export against PyTorch with onnxruntime."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import torch

from pedrec.atomic import atomic_path
from pedrec.nn.model import PedRecNet, PedRecOutput

OUTPUT_NAMES: tuple[str, ...] = PedRecOutput._fields
INPUT_NAME = "images"
DEFAULT_OPSET = 17


def export_onnx(
    model: PedRecNet, path: str | Path, batch_size: int = 1, opset: int = DEFAULT_OPSET, dynamic_batch: bool = True
) -> Path:
    """Write ``model`` (put in eval mode) as ONNX to ``path`` atomically; outputs named as PedRecOutput.

    Uses the TorchScript-based exporter, which needs no extra packages (the dynamo exporter needs onnxscript).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    model = model.eval()
    h, w = model.config.input_size
    device = next(model.parameters()).device
    dummy = torch.zeros(batch_size, 3, h, w, device=device)
    axes = {name: {0: "batch"} for name in (INPUT_NAME, *OUTPUT_NAMES)} if dynamic_batch else None
    with atomic_path(path, suffix=".tmp.onnx") as tmp, warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore", category=DeprecationWarning)
        torch.onnx.export(
            model,
            (dummy,),
            str(tmp),
            input_names=[INPUT_NAME],
            output_names=list(OUTPUT_NAMES),
            dynamic_axes=axes,
            opset_version=opset,
            dynamo=False,
        )
    return path


def run_onnx(path: str | Path, images: np.ndarray) -> dict[str, np.ndarray]:
    """Run an exported model with onnxruntime on CPU -> {output name: array}."""
    import onnxruntime as ort

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    names = [o.name for o in session.get_outputs()]
    values = session.run(names, {INPUT_NAME: np.ascontiguousarray(images, dtype=np.float32)})
    return dict(zip(names, values, strict=True))


def compare_onnx(model: PedRecNet, path: str | Path, images: torch.Tensor) -> dict[str, float]:
    """Max absolute difference per output between PyTorch (eval mode) and onnxruntime on ``images``."""
    model = model.eval()
    with torch.no_grad():
        ref = model(images.to(next(model.parameters()).device))._asdict()
    got = run_onnx(path, images.cpu().numpy())
    missing = sorted(set(ref) - set(got))
    if missing:
        raise ValueError(f"{path}: ONNX model lacks outputs {missing}")
    return {name: float(np.max(np.abs(ref[name].cpu().numpy() - got[name]))) for name in ref}
