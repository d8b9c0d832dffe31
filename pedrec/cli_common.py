"""Shared plumbing for the `simgen` and `pedrec` command lines.

Each subcommand lives in its own module exposing ``register(subparsers)``, which adds an argparse
parser and sets ``func`` (called with the parsed namespace; returns an exit code). Modules keep heavy
imports (torch, mujoco) inside their functions so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence


class CliError(Exception):
    """An error the user can fix (bad input file, bad option); printed without a traceback."""


def build_parser(prog: str, description: str, modules: Sequence[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description=description)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in modules:
        importlib.import_module(name).register(sub)
    return parser


def run(prog: str, description: str, modules: Sequence[str], argv: Sequence[str] | None = None) -> int:
    parser = build_parser(prog, description, modules)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (CliError, FileNotFoundError, ValueError, KeyError) as exc:
        if isinstance(exc, KeyError):
            msg = exc.args[0] if exc.args else str(exc)
        else:
            msg = str(exc)
        print(f"{prog} {args.command}: error: {msg}", file=sys.stderr)
        return 1
