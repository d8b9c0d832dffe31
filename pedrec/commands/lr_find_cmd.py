"""`pedrec lr-find --config C [--set k=v] [--out DIR]`: lr range test, writes lr_find.png and lr_find.json."""

from __future__ import annotations

import argparse

from pedrec.commands.train_cmd import add_config_args, load_config_args


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("lr-find", help="learning-rate range test (PNG of loss vs lr)")
    add_config_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pedrec.train.lr_find import lr_find

    cfg = load_config_args(args)
    lr_find(cfg, args.out)
    return 0
