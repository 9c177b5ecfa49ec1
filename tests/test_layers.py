"""The layers of raymarch_core import only downward (the import-linter contract in
pyproject.toml, drawn in docs/ARCHITECTURE.md), and no module imports itself back through
others: no cycle anywhere, inside the subpackages too.  Imports inside functions count."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import grimp
from conftest import ROOT


def test_the_layers_contract_is_kept():
    lint = Path(sys.executable).parent / "lint-imports"
    result = subprocess.run([str(lint), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "1 kept, 0 broken" in result.stdout, result.stdout + result.stderr


def cycles(graph) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph.modules):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.find_modules_directly_imported_by(start))))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on.add(start)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.find_modules_directly_imported_by(w)))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    group = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        group.append(w)
                        if w == v:
                            break
                    if len(group) > 1:
                        found.append(sorted(group))
    return found


def test_no_module_imports_itself_back():
    graph = grimp.build_graph("raymarch_core", include_external_packages=False)
    assert cycles(graph) == []


def test_the_cycle_finder_finds_a_planted_cycle():
    graph = grimp.build_graph("raymarch_core", include_external_packages=False)
    graph.add_import(importer="raymarch_core.nodes", imported="raymarch_core.scene")  # scene -> ... -> nodes
    assert any({"raymarch_core.nodes", "raymarch_core.scene"} <= set(group) for group in cycles(graph))


def test_the_three_known_edges_stay_cut():
    """The loader registers the node types through node_types (one module above them), the
    mesh kernel's error lives with the nodes, and the course never reaches the commands."""
    graph = grimp.build_graph("raymarch_core", include_external_packages=False)
    for importer, imported in (("raymarch_core.operators", "raymarch_core.engines.mesh"),
                               ("raymarch_core.course.mine", "raymarch_core.commands.common"),
                               ("raymarch_core.sdf", "raymarch_core.checks.analytic"),
                               ("raymarch_core.cull", "raymarch_core.sdf")):
        assert not graph.direct_import_exists(importer=importer, imported=imported), f"{importer} -> {imported}"


def test_no_benchmark_or_tool_imports_the_cli():
    """Scripts use the library's functions (limits.parse_size, paths.lesson_scenes,
    commands.workbook.build_workbook); the CLI is for people (a benchmark may time the command
    as a process)."""
    import ast

    for path in sorted([*(ROOT / "benchmarks").glob("*.py"), *(ROOT / "tools").glob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            assert not any(n == "raymarch_core.cli" or n.startswith("raymarch_core.cli.") for n in names), \
                f"{path.name} imports the CLI module"
