"""Architecture rules: pedrec's core imports neither torch nor mujoco; pedrec never imports simgen; no import
cycles; no upward imports (each package's children in layers, see LAYERS)."""

from __future__ import annotations

import ast
import functools
import importlib.util
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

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


# --- import graph: no cycles, no upward imports --------------------------------------------------------------
#
# The graph holds every import of every module of pedrec and simgen, at the top or inside a function (those
# hold cycles together just as well), except those under ``if TYPE_CHECKING:``. An edge goes to the most specific
# module named (``from a.b import c`` -> ``a.b.c`` where that is a module, else ``a.b``). A submodule's implicit
# import of its parent packages is not an edge (every module would import its package's __init__).

PACKAGES = ("pedrec", "simgen")
#: Packages whose cycles are tolerated until they are broken; none now (pedrec.nn's checkpoint -> model ->
#: pretrained -> checkpoint went with pedrec/nn/torchfile.py). A listed package without a cycle fails the test.
CYCLES_TOLERATED_IN: tuple[str, ...] = ()

#: Layers of a package's children, lowest first: a child may import only children of lower layers (not its peers
#: in the same layer, not the layers above). Every child of a listed package must be listed.
LAYERS: dict[str, list[tuple[str, ...]]] = {
    "pedrec": [("errors",), ("atomic", "skeleton", "codecs", "config", "machine", "cli_common", "boxes"),
               ("geometry", "draw"), ("dataset",), ("transforms",), ("nn",), ("eval",),
               ("predict", "export", "train"), ("commands",), ("cli",)],
    "simgen": [("readonly",), ("mocap", "humanoid"), ("retarget",), ("scene",), ("render",), ("labels",),
               ("generate", "export", "stats"), ("show",), ("commands",), ("cli",)],
    "simgen.mocap": [("errors", "quaternion", "rig"), ("clip",), ("bvh",), ("amc", "procedural"), ("sources",)],
    "simgen.humanoid": [("joints", "cache"), ("skeleton",), ("frames", "looks"), ("bodies",), ("mjcf",)],
    "simgen.humanoid.bodies": [("lofted",), ("anny",)],
    "simgen.humanoid.bodies.lofted": [("params", "loft", "appearance"), ("shapes",), ("skeleton",), ("visuals",)],
    "simgen.humanoid.bodies.anny": [("basis",), ("topology", "skeleton_fit", "surface"), ("build",), ("body",),
                                    ("looks_adapter",), ("mujoco_skins",)],
    "simgen.retarget": [("mapping", "trajectory", "ground"), ("targets", "preview"), ("ik",)],
    "simgen.scene": [("owners", "camera", "world", "scenario_config", "actors", "physics"), ("lighting", "photos")],
    "simgen.render": [("backend", "effects", "composite", "flow"), ("renderer",)],
    "simgen.labels": [("visibility", "skin_hits"), ("raycheck",), ("labeler",)],
    "simgen.generate": [("episode",), ("plan",), ("shard",), ("job",)],
    "simgen.export": [("common",), ("coco", "usd")],
    "simgen.stats": [("labels",), ("compute", "plots"), ("report",)],
}


def _module_files() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        for path in (REPO_ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(REPO_ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join(parts)] = path
    return mods


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return out


@functools.cache
def import_graph() -> dict[str, frozenset[str]]:
    """Module -> the project modules it imports (see the note above); built once per test process."""
    mods = _module_files()

    def known(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, frozenset[str]] = {}
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(), str(path))
        skip = _type_checking_nodes(tree)
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        targets: set[str] = set()
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            if isinstance(node, ast.Import):
                targets.update(t for a in node.names if (t := known(a.name)))
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    target = sub if sub in mods else known(base)
                    if target:
                        targets.add(target)
        targets.discard(mod)
        graph[mod] = frozenset(targets)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _within(mod: str, package: str) -> bool:
    return mod == package or mod.startswith(package + ".")


def test_the_import_graph_sees_imports_inside_functions_and_skips_type_checking():
    graph = import_graph()
    assert "simgen.generate.shard" in graph["simgen.generate.job"]  # imported inside run_render
    assert "simgen.humanoid.bodies.anny.body" not in graph["simgen.humanoid.bodies.anny.build"]  # TYPE_CHECKING
    assert {"simgen.humanoid.bodies.anny", "simgen.humanoid.bodies.lofted"} <= graph["simgen.humanoid.bodies"]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycles():
    cycles = _cycles(import_graph())
    tolerated = [c for c in cycles if any(all(_within(m, p) for m in c) for p in CYCLES_TOLERATED_IN)]
    assert [c for c in cycles if c not in tolerated] == []
    stale = [p for p in CYCLES_TOLERATED_IN if not any(all(_within(m, p) for m in c) for c in tolerated)]
    assert stale == [], f"no cycle left in {stale}: take it off CYCLES_TOLERATED_IN"


def _child(mod: str, package: str) -> str:
    return mod[len(package) + 1 :].split(".")[0]


def test_every_child_of_a_layered_package_has_a_layer():
    mods = _module_files()
    for package, layers in LAYERS.items():
        children = {_child(m, package) for m in mods if m.startswith(package + ".")}
        listed = [c for layer in layers for c in layer]
        assert sorted(listed) == sorted(children), (package, sorted(set(children) ^ set(listed)))


def test_no_upward_imports():
    rank = {p: {c: i for i, layer in enumerate(layers) for c in layer} for p, layers in LAYERS.items()}
    upward = []
    for mod, targets in import_graph().items():
        for target in targets:
            for package, ranks in rank.items():
                if not (mod.startswith(package + ".") and target.startswith(package + ".")):
                    continue
                a, b = _child(mod, package), _child(target, package)
                if a != b and ranks[a] <= ranks[b]:
                    upward.append(f"{mod} -> {target} ({package}: {a} is not above {b})")
    assert upward == []
