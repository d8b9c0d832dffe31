"""Shared plumbing for the `simgen` and `pedrec` command lines.

Each subcommand lives in its own module exposing ``register(subparsers)``, which adds an argparse
parser and sets ``func`` (called with the parsed namespace; returns an exit code). Modules keep heavy
imports (torch, mujoco) inside their functions so that ``--help`` stays fast.

Errors: a subcommand raises the project's error family for bad input (:class:`pedrec.errors.InputError` and
its subclasses, and the ValueError / KeyError / OSError the readers raise naming their file); the command line
prints it as one line, ``<command>: error: <file>: <message>``, and exits with 1. ``--verbose`` adds the full
detail and the traceback. Anything else is a bug and keeps Python's traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Iterator, Sequence

from pedrec.errors import InputError, full_detail, one_line


class CliError(InputError):
    """An error the user can fix (bad input file, bad option); printed without a traceback."""


#: The exceptions a command line reports as one line (exit 1): bad input, not bugs.
USER_ERRORS: tuple[type[BaseException], ...] = (InputError, ValueError, KeyError, OSError)


def _leaf_parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    """The parsers of every runnable (sub)command below `parser`."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield parser
        return
    for action in subs:
        for child in dict.fromkeys(action.choices.values()):  # aliases map to the same parser
            yield from _leaf_parsers(child)


def build_parser(prog: str, description: str, modules: Sequence[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("--verbose", action="store_true", help="on an error, print its full detail and traceback")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in modules:
        importlib.import_module(name).register(sub)
    for leaf in _leaf_parsers(parser):
        if leaf is parser:
            continue
        # SUPPRESS: an unset subcommand flag must not overwrite `prog --verbose COMMAND`
        leaf.add_argument("--verbose", action="store_true", default=argparse.SUPPRESS,
                          help="on an error, print its full detail and traceback")
        leaf.set_defaults(_command_name=leaf.prog)
    return parser


def report_error(command: str, exc: BaseException, verbose: bool = False) -> None:
    """Print `exc` as ``<command>: error: <one line>`` on stderr; with `verbose` its detail and traceback."""
    print(f"{command}: error: {one_line(exc)}", file=sys.stderr)
    if verbose:
        detail = full_detail(exc)
        if detail:
            print(detail, file=sys.stderr)
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)


def run(prog: str, description: str, modules: Sequence[str], argv: Sequence[str] | None = None) -> int:
    parser = build_parser(prog, description, modules)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as exc:
        report_error(getattr(args, "_command_name", f"{prog} {args.command}"), exc, bool(args.verbose))
        return 1
