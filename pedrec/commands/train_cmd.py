"""`pedrec train --config C [--set k=v ...] [--out DIR] [--resume]`: run the staged trainer (see docs/training.md)."""

from __future__ import annotations

import argparse


def add_config_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, metavar="YAML", help="training config (configs/*.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key, e.g. --set data.train.0.path=out/circle-seed0 (repeatable)")
    p.add_argument("--out", metavar="DIR", help="run folder (default: the config's `out`)")


def load_config_args(args: argparse.Namespace):
    """The training config of --config with its --set overrides; a config without training data is an error."""
    from pedrec.config import ConfigError
    from pedrec.train.config import load_train_config

    cfg = load_train_config(args.config, args.overrides)
    if not cfg.data.train:
        raise ConfigError(str(args.config), "data.train", "no training dataset configured")
    return cfg


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("train", help="train PedRecNet from a YAML config (single process or torchrun)")
    add_config_args(p)
    p.add_argument("--resume", action="store_true", help="continue exactly from DIR/last.pt")
    p.add_argument("--epochs", type=int, metavar="N", help="stop after N epochs in this call (resume later)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pedrec.cli_common import CliError
    from pedrec.train.trainer import train

    cfg = load_config_args(args)
    if args.epochs is not None and args.epochs < 1:
        raise CliError(f"--epochs must be >= 1, got {args.epochs}")
    # flushed, so the early speed/ETA line shows at once also when the output goes to a log file
    train(cfg, args.out, resume=args.resume, stop_after=args.epochs, log=lambda line: print(line, flush=True))
    return 0
