"""`simgen` command line: mocap retargeting, rendering, dataset validation, export and statistics."""

from __future__ import annotations

from collections.abc import Sequence

from pedrec.cli_common import run

#: Subcommand modules, each with ``register(subparsers)``. Only working commands are listed.
SUBCOMMANDS: list[str] = [
    "simgen.commands.render_cmd",
    "simgen.commands.validate_cmd",
    "simgen.commands.stats_cmd",
    "simgen.commands.retarget_cmd",
    "simgen.commands.preview_cmd",
    "simgen.commands.show_cmd",
    "simgen.commands.export_cmd",
]


def main(argv: Sequence[str] | None = None) -> int:
    return run("simgen", "Pedestrian simulation: retarget mocap, render labelled datasets.", SUBCOMMANDS, argv)


if __name__ == "__main__":
    raise SystemExit(main())
