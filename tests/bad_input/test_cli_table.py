"""Each CLI on the malformed-input table (tests/bad_input/table.py): exit code 1, one line on stderr of the form
``<command>: error: <file>: ...`` naming the file at fault, no traceback, and no output left behind."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

from tests.bad_input.table import CASES, MARKER, Case
from tests.bad_input.world import World, build_world

pytestmark = pytest.mark.slow


@pytest.fixture(scope="session")
def world(tmp_path_factory) -> World:
    import torch

    torch.set_num_threads(1)
    return build_world(tmp_path_factory.mktemp("world"))


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """Run `pedrec` or `simgen` in this process -> (exit code, stdout, stderr). An exception escaping main is
    what a user sees as a traceback: it is re-raised here, failing the test."""
    from pedrec.cli import main as pedrec_main
    from simgen.cli import main as simgen_main

    main = {"pedrec": pedrec_main, "simgen": simgen_main}[argv[0]]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv[1:])
    return code, out.getvalue(), err.getvalue()


def command_of(argv: list[str]) -> str:
    words = [argv[0], argv[1]]
    if argv[1] == "export" and argv[0] == "simgen":
        words.append(argv[2])
    return " ".join(words)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_malformed_input_fails_cleanly(case: Case, world: World, tmp_path: Path) -> None:
    argv, name, absent = case.setup(world, tmp_path)
    code, _, err = run_cli(argv)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, err
    assert code == 1, f"exit code {code}; stderr: {err}"
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}:\n{err}"
    prefix = f"{command_of(argv)}: error: "
    assert lines[0].startswith(prefix), lines[0]
    assert name in lines[0], f"the error does not name {name!r}: {lines[0]}"
    assert not re.search(r"\n", lines[0])
    left = [str(p) for p in absent if p.exists()]
    assert not left, f"left behind after the failure: {left}"
    assert not (tmp_path / MARKER).exists(), "a checkpoint's code payload ran"
