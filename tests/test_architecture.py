"""Architecture rules: pedrec's core imports neither torch nor mujoco; pedrec never imports simgen."""

import importlib.util
import pkgutil
import re
import subprocess
import sys

from tests.conftest import REPO_ROOT

# Core modules and packages (every submodule of a package is checked).
CORE = ["pedrec.skeleton", "pedrec.geometry", "pedrec.config", "pedrec.codecs", "pedrec.atomic", "pedrec.errors",
        "pedrec.boxes", "pedrec.dataset",
        "pedrec.transforms", "pedrec.eval.metrics", "pedrec.eval.coco_eval", "pedrec.eval.summary",
        "pedrec.eval.breakdown", "pedrec.eval.tables", "pedrec.eval.decode", "pedrec.eval.labels", "pedrec.eval.report",
        "pedrec.draw"]


def _core_modules() -> list[str]:
    mods = []
    for name in CORE:
        spec = importlib.util.find_spec(name)
        if spec is None:
            continue
        mods.append(name)
        if spec.submodule_search_locations:
            mods += [f"{name}.{m.name}" for m in pkgutil.iter_modules(spec.submodule_search_locations)]
    return mods


def test_core_is_torch_and_mujoco_free():
    mods = _core_modules()
    assert {"pedrec.skeleton", "pedrec.geometry", "pedrec.dataset.reader", "pedrec.dataset.validate"} <= set(mods)
    # One interpreter imports them in turn and names the first module after which a forbidden one appears.
    code = (
        "import importlib, sys\n"
        f"for mod in {mods!r}:\n"
        "    importlib.import_module(mod)\n"
        "    bad = [m for m in ('torch', 'mujoco', 'torchvision', 'simgen') if m in sys.modules]\n"
        "    if bad:\n"
        "        print(mod, ','.join(bad)); break\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO_ROOT,
                         check=True).stdout.strip()
    assert out == "", f"import {out.split()[0]} pulled in {out.split()[-1]}"


def test_pedrec_never_imports_simgen():
    pattern = re.compile(r"^\s*(from|import)\s+simgen\b", re.MULTILINE)
    offenders = [str(p.relative_to(REPO_ROOT)) for p in (REPO_ROOT / "pedrec").rglob("*.py")
                 if pattern.search(p.read_text())]
    assert offenders == []
