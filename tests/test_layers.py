"""The package's import graph: floors that only look down, no cycles, no long files.

Every module under ``src/armswing`` is parsed with :mod:`ast` (imports at any depth, so a
function-local import counts like one at the top; ``import armswing.x``, ``from armswing.x
import y`` and relative imports) and the graph of armswing modules is built from them:

- no cycle: every strongly connected component of the graph is a single module;
- no module imports from a floor above its own (:data:`FLOORS`, lowest first; a module's
  floor is that of the longest name of the table it falls under, and every module has one);
- no source file under ``src/`` is longer than :data:`MAX_LINES` lines, but those still to
  be split (:data:`STILL_LONG`), which may only shrink.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src"
PACKAGE = ROOT / "armswing"
MAX_LINES = 600
STILL_LONG: dict[str, int] = {}
"""The files over :data:`MAX_LINES` still to be split (issue "The first hour", item 4), at
their present length: none may grow, and one brought under the limit leaves the table."""

FLOORS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "helpers",
        (
            "armswing",  # the package itself: version, numba cache check
            "armswing.errors",
            "armswing.outputs",
            "armswing.chromium",
            "armswing.numba_cache",
            "armswing.numba_struct",
        ),
    ),
    ("robots", ("armswing.robots",)),  # the bundled models and their generators
    ("robot", ("armswing.robot",)),  # a robot config, its model, limits, checks
    ("fslip", ("armswing.fslip",)),  # the F-SLIP model and the jump planner
    ("wholebody", ("armswing.wholebody",)),  # the whole-body jump optimiser (planar model)
    ("wbc", ("armswing.wbc",)),  # the QP whole-body controller
    ("sim", ("armswing.sim",)),  # the simulation backends and loop
    ("planning", ("armswing.planning",)),  # the planners behind one interface, by name
    ("render", ("armswing.render",)),  # video and filmstrip of a robot's motion
    ("experiment", ("armswing.experiment",)),  # one jump (or series): plan, track, log
    ("evaluation", ("armswing.evaluation",)),  # metrics and the paper's report
    ("sweep", ("armswing.sweep",)),  # sweeps over factors and their report
    ("viewer", ("armswing.viewer",)),  # the robot in a browser, its screenshots
    ("cli", ("armswing.cli", "armswing.__main__")),  # the ``armswing`` command and its subcommands
)
"""The floors of the package, lowest first: a module may import from its own floor and
the floors below it, never from one above."""


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def package_modules() -> dict[str, Path]:
    """Every module of the package by its dotted name (not numba's generated modules)."""
    return {
        module_name(path): path
        for path in sorted(PACKAGE.rglob("*.py"))
        if "__pycache__" not in path.parts
    }


def imported_modules(name: str, path: Path, modules: Iterable[str]) -> set[str]:
    """The armswing modules the module ``name`` (at ``path``) imports, at any depth."""
    known = set(modules)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                source = ".".join([*base, *([node.module] if node.module else [])])
            else:
                source = node.module or ""
            # ``from armswing.x import y``: the module ``armswing.x.y`` if there is one
            targets = [
                f"{source}.{alias.name}" if f"{source}.{alias.name}" in known else source
                for alias in node.names
            ]
        else:
            continue
        for target in targets:
            # ``import armswing.x.y`` where only ``armswing.x`` is a module: the longest one
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = package_modules()
    return {name: imported_modules(name, path, modules) for name, path in modules.items()}


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return sorted(found)


def floor_of(module: str) -> int | None:
    """The floor (its index in :data:`FLOORS`) of ``module``; None if the table has none."""
    best: tuple[int, int] | None = None  # (length of the matched name, floor)
    for floor, (_, prefixes) in enumerate(FLOORS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and (
                best is None or len(prefix) > best[0]
            ):
                best = (len(prefix), floor)
    return None if best is None else best[1]


def upward_imports(graph: Mapping[str, set[str]]) -> list[str]:
    found = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            low, high = floor_of(module), floor_of(target)
            if low is not None and high is not None and high > low:
                found.append(f"{module} ({FLOORS[low][0]}) imports {target} ({FLOORS[high][0]})")
    return found


def long_files(still_long: Mapping[str, int] = STILL_LONG) -> list[str]:
    """Files over :data:`MAX_LINES` lines that are not in ``still_long``, or longer than
    it allows them; and entries of ``still_long`` that are no longer long."""
    found = []
    for path in sorted(ROOT.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        lines = len(path.read_text(encoding="utf-8").splitlines())
        name = str(path.relative_to(ROOT.parent))
        allowed = still_long.get(name, MAX_LINES)
        if lines > allowed:
            found.append(f"{name}: {lines} lines (at most {allowed})")
        elif name in still_long and lines <= MAX_LINES:
            found.append(f"{name}: {lines} lines, now within the limit: remove it from STILL_LONG")
    missing = [name for name in still_long if not (ROOT.parent / name).is_file()]
    return found + [f"{name}: in STILL_LONG but not a file" for name in missing]


def test_the_graph_sees_every_kind_of_import(tmp_path: Path) -> None:
    """Function-local, ``from ... import module``, dotted and relative imports all count."""
    modules = ["armswing.a", "armswing.a.b", "armswing.a.c", "armswing.d", "armswing.e"]
    source = tmp_path / "c.py"
    source.write_text(
        "import os\n"
        "from . import b\n"
        "def f():\n"
        "    from armswing.d import thing\n"
        "    import armswing.e.missing\n"
    )
    assert imported_modules("armswing.a.c", source, modules) == {
        "armswing.a.b",
        "armswing.d",
        "armswing.e",
    }
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_every_module_has_a_floor() -> None:
    found = [m for m in package_modules() if floor_of(m) is None]
    assert not found, "no floor in FLOORS:\n" + "\n".join(found)


def test_the_import_graph_has_no_cycle() -> None:
    found = cycles(import_graph())
    assert not found, "cycles:\n" + "\n".join(" <-> ".join(c) for c in found)


def test_no_module_imports_from_a_floor_above_its_own() -> None:
    found = upward_imports(import_graph())
    assert not found, "upward imports:\n" + "\n".join(found)


def test_no_source_file_is_longer_than_the_limit() -> None:
    """Every file within :data:`MAX_LINES`, but the ones of :data:`STILL_LONG`, which may
    only shrink."""
    found = long_files()
    assert not found, f"over {MAX_LINES} lines:\n" + "\n".join(found)
    assert all(n > MAX_LINES for n in STILL_LONG.values())
