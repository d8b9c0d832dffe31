"""`pedrec export CHECKPOINT --onnx model.onnx`: export a checkpoint to ONNX and check it with onnxruntime."""

from __future__ import annotations

import argparse

from pedrec.atomic import check_output_file
from pedrec.cli_common import CliError

#: Largest PyTorch/onnxruntime difference accepted by the check.
TOLERANCE = 1e-4
#: The opsets the TorchScript-based exporter writes for PedRecNet (its arange needs 11).
MIN_OPSET, MAX_OPSET = 11, 20


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("export", help="export a PedRecNet checkpoint to ONNX")
    p.add_argument("checkpoint", help="checkpoint file written by pedrec.nn.checkpoint.save")
    p.add_argument("--onnx", required=True, metavar="PATH", help="ONNX file to write")
    p.add_argument("--opset", type=int, default=17, help="ONNX opset (default 17)")
    p.add_argument("--batch", type=int, default=2, help="batch size of the check input (batch axis is dynamic)")
    p.add_argument("--no-check", action="store_true", help="skip the onnxruntime comparison")
    p.add_argument("--seed", type=int, default=0, help="seed of the random check input")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from pedrec.export import compare_onnx, export_onnx
    from pedrec.nn import checkpoint

    if args.batch < 1:
        raise CliError(f"--batch must be >= 1, got {args.batch}")
    if not MIN_OPSET <= args.opset <= MAX_OPSET:
        raise CliError(f"--opset {args.opset}: the exporter writes opsets {MIN_OPSET} to {MAX_OPSET}")
    check_output_file(args.onnx, "ONNX file")
    model, _ = checkpoint.load(args.checkpoint)
    try:
        path = export_onnx(model, args.onnx, opset=args.opset)
    except (RuntimeError, torch.onnx.errors.OnnxExporterError) as exc:
        first = str(exc).strip().splitlines()[0][:140] if str(exc).strip() else type(exc).__name__
        raise CliError(f"{args.onnx}: ONNX export at opset {args.opset} failed ({first})", detail=str(exc)) from None
    print(f"wrote {path} ({model.config.backbone}, input {model.config.input_height}x{model.config.input_width})")
    if args.no_check:
        return 0
    h, w = model.config.input_size
    images = torch.randn(args.batch, 3, h, w, generator=torch.Generator().manual_seed(args.seed))
    diffs = compare_onnx(model, path, images)
    worst = max(diffs, key=diffs.get)
    print(f"onnxruntime vs PyTorch: max abs difference {diffs[worst]:.2e} ({worst})")
    if diffs[worst] > TOLERANCE:
        raise CliError(f"ONNX outputs differ from PyTorch by {diffs[worst]:.2e} > {TOLERANCE} in {worst!r}")
    return 0
