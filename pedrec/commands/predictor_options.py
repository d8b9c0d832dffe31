"""The command-line options that load a checkpoint as a predictor, shared by `pedrec eval` and `pedrec predict`."""

from __future__ import annotations

import argparse
from typing import Any

from pedrec.cli_common import CliError


def add_predictor_options(p: argparse.ArgumentParser) -> None:
    """--checkpoint, --flip-test, --batch-size, --bf16, --device and --threads."""
    p.add_argument("--checkpoint", required=True, help="checkpoint written by pedrec.nn.checkpoint.save")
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
    if args.threads is not None:
        set_threads(args.threads)


def load_args_predictor(args: argparse.Namespace) -> Any:
    """The predictor of --checkpoint on --device (with --bf16)."""
    from pedrec.eval.inference import load_predictor

    return load_predictor(args.checkpoint, device=args.device, bf16=args.bf16)[0]
