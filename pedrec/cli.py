"""`pedrec` command line: model export, training, evaluation and inference."""

from __future__ import annotations

from collections.abc import Sequence

from pedrec.cli_common import run

#: Subcommand modules, each with ``register(subparsers)``. Only working commands are listed.
SUBCOMMANDS: list[str] = [
    "pedrec.commands.export_cmd",
    "pedrec.commands.train_cmd",
    "pedrec.commands.lr_find_cmd",
    "pedrec.commands.eval_cmd",
    "pedrec.commands.predict_cmd",
    "pedrec.commands.sim2real_cmd",
]


def main(argv: Sequence[str] | None = None) -> int:
    return run("pedrec", "PedRecNet: 2D/3D human pose, visibility and body/head orientation.", SUBCOMMANDS, argv)


if __name__ == "__main__":
    raise SystemExit(main())
