"""The command-line options that load a checkpoint as a predictor, shared by `pedrec eval` and `pedrec predict`."""

from __future__ import annotations

import argparse
from typing import Any

from pedrec.cli_common import CliError


def add_predictor_options(p: argparse.ArgumentParser) -> None:
    """--checkpoint, --flip-test, --batch-size, --bf16, --device and --threads."""
    p.add_argument("--checkpoint", required=True, help="checkpoint written by pedrec.nn.checkpoint.save, or "
                   "builtin:blazepose (off-the-shelf BlazePose, no training)")
    p.add_argument("--flip-test", action="store_true", help="merge with the prediction of the flipped crop")
    p.add_argument("--batch-size", type=int, default=32, help="crops per forward pass (default 32)")
    p.add_argument("--bf16", action="store_true", help="bfloat16 autocast (fast on CPUs with AMX)")
    p.add_argument("--device", default="cpu", help="torch device (default cpu)")
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: torch's choice)")


def check_predictor_options(args: argparse.Namespace) -> None:
    """Reject bad values with a CliError and apply --threads."""
    from pedrec.eval.inference import set_threads

    if args.batch_size < 1:
        raise CliError(f"--batch-size must be >= 1, got {args.batch_size}")
    check_device(args.device)
    if args.threads is not None:
        set_threads(args.threads)


def check_device(name: str) -> None:
    """Reject a --device that torch does not know, or CUDA where there is none, before any work."""
    import torch

    try:
        device = torch.device(name)
    except (RuntimeError, ValueError, TypeError):
        raise CliError(f"--device {name!r}: not a torch device (cpu, cuda, cuda:N, ...)") from None
    if device.type == "cuda" and not torch.cuda.is_available():
        raise CliError(f"--device {name!r}: CUDA is not available on this machine")
    if device.type == "cuda" and device.index is not None and device.index >= torch.cuda.device_count():
        raise CliError(f"--device {name!r}: this machine has {torch.cuda.device_count()} CUDA device(s)")
    if device.type not in ("cpu", "cuda", "mps", "xpu"):
        raise CliError(f"--device {name!r}: not a device pedrec runs on (cpu, cuda, cuda:N)")


def load_args_predictor(args: argparse.Namespace) -> Any:
    """The predictor of --checkpoint on --device (with --bf16)."""
    from pedrec.eval.inference import load_predictor

    return load_predictor(args.checkpoint, device=args.device, bf16=args.bf16)[0]
