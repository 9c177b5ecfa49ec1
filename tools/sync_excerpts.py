"""Keep the code excerpts of the lesson READMEs equal to the source.

    python tools/sync_excerpts.py          rewrite every excerpt from the source
    python tools/sync_excerpts.py --check  exit 1 (and say where) if one is stale

An excerpt is written in a README as

    <!-- excerpt: raymarch_core/march.py march -->
    ```python
    ...
    ```
    <!-- /excerpt -->

naming a file and a top-level function, class or constant in it, or a method or a
constant of a class as ``Class.method`` (so that a lesson shows a node's distance, not
its mesh).  A constant that holds GLSL (a string) is shown as its text, in a ```glsl block.
A scene file and a node type (``scenes/lesson6/workshop.toml repeat``) name the GLSL the gl
engine generates for that node of that scene.

A node table, ``<!-- nodes: shapes -->`` ... ``<!-- /nodes -->``, is written from the DOC of
every node type that raymarch_core/shapes.py registers, and a list of their names in prose as
``<!-- node-names: shapes -->`` ... ``<!-- /node-names -->`` (``<!-- node-names: shapes
-capsule -->`` leaves the capsule out).  The files: the lesson READMEs, README.md,
scenes/README.md and docs/ARCHITECTURE.md.

A lesson's list of exercises is written as ``<!-- exercises: N -->`` ...
``<!-- /exercises -->`` and made from the grader's own list (course/exercises/), so
that the README names every function with its signature and named cases.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BLOCK = re.compile(r"(<!-- excerpt: (\S+) ([\w.]+) -->\n)```\w*\n.*?```\n(<!-- /excerpt -->)", re.S)


def _module(path: str):
    import importlib

    sys.path.insert(0, str(ROOT))
    return importlib.import_module(path.removesuffix(".py").replace("/", "."))


def generated(path: str, node: str) -> tuple[str, str]:
    """("glsl", the function the gl engine generates for the first ``node`` of the scene)."""
    sys.path.insert(0, str(ROOT))
    from raymarch_core.engines.glsl import generate
    from raymarch_core.scene import load_scene

    source = generate(load_scene(ROOT / path))
    found = re.search(rf"^real n\d+\(vec3r p\) {{  // {re.escape(node)}\n.*?^}}\n", source, re.S | re.M)
    if found is None:
        raise SystemExit(f"{path}: the generated GLSL has no {node} node")
    return "glsl", found.group(0)


def excerpt(path: str, name: str) -> tuple[str, str]:
    """(language, text) of a top-level definition or a constant's string value; for a scene
    (.toml), the GLSL generated for its first node of that type."""
    if path.endswith(".toml"):
        return generated(path, name)
    source = (ROOT / path).read_text()
    if "." in name:
        owner, method = name.split(".", 1)
        for node in ast.parse(source).body:
            if isinstance(node, ast.ClassDef) and node.name == owner:
                for item in node.body:
                    if isinstance(item, ast.FunctionDef) and item.name == method:
                        lines = source.splitlines()[item.lineno - 1:item.end_lineno]
                        indent = len(lines[0]) - len(lines[0].lstrip())
                        return "python", "\n".join(line[indent:] for line in lines) + "\n"
                    if isinstance(item, ast.AnnAssign | ast.Assign) and method in (
                            [getattr(t, "id", None) for t in item.targets] if isinstance(item, ast.Assign)
                            else [getattr(item.target, "id", None)]):
                        value = getattr(_module(path), owner).__dict__[method]
                        if isinstance(value, str):
                            return "glsl", value.strip("\n") + "\n"
        raise SystemExit(f"{path}: no method {name}")
    for node in ast.parse(source).body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and node.name == name:
            start = min([node.lineno] + [d.lineno for d in node.decorator_list])
            return "python", "\n".join(source.splitlines()[start - 1:node.end_lineno]) + "\n"
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            value = getattr(_module(path), name)
            if isinstance(value, str):
                return "glsl", value.strip("\n") + "\n"
    raise SystemExit(f"{path}: no top-level {name}")


EXERCISES = re.compile(r"(<!-- exercises: (\d) -->\n).*?(<!-- /exercises -->)", re.S)


def exercise_list(lesson: int) -> str:
    """The lesson's exercises as the README shows them: the commands, then one row a function."""
    sys.path.insert(0, str(ROOT))
    from raymarch_core.course.exercises import EXERCISES as ALL

    def cell(text: str) -> str:  # a | in a cell (|p - c|) would end the cell
        return text.replace("|", "\\|")

    rows = "\n".join(f"| `{ex.signature}` | {cell(ex.topic)} | {cell('; '.join(c.name for c in ex.cases))} |"
                     for ex in ALL[lesson])
    return (f"Write these functions in [exercise.py](exercise.py), then grade them:\n\n"
            f"    raymarch lesson {lesson} --check                 # or: raymarch lesson {lesson} --check my_file.py\n"
            f"    raymarch lesson {lesson} --new DIR               # or grow your own marcher, DIR/mymarcher.py,\n"
            f"    raymarch lesson {lesson} --check DIR --watch     # and have it graded at every save\n\n"
            f"| function | what it computes | its named cases, graded first |\n|---|---|---|\n{rows}\n\n")


NODE_TABLE = re.compile(r"(<!-- nodes: (\w+) -->\n).*?(<!-- /nodes -->)", re.S)
NODE_NAMES = re.compile(r"(<!-- node-names: (\w+)((?: -\w+)*) -->).*?(<!-- /node-names -->)", re.S)


def node_types(module: str) -> list:
    """The registered node types defined in raymarch_core/MODULE.py, in registration order."""
    sys.path.insert(0, str(ROOT))
    import raymarch_core.node_types  # noqa: F401 - registers them all
    from raymarch_core.nodes import NODE_TYPES

    found = [cls for cls in NODE_TYPES.values() if cls.__module__ == f"raymarch_core.{module}"]
    if not found:
        raise SystemExit(f"raymarch_core/{module}.py registers no node type")
    return found


def node_table(module: str) -> str:
    """The module's node types as a table, one row each from its DOC."""
    rows = []
    for cls in node_types(module):
        if len(cls.DOC) != 3:
            raise SystemExit(f"{cls.__name__} ({cls.type_name}) has no DOC row (keys, what, exact or bound)")
        cells = [c.replace("|", "\\|") for c in cls.DOC]
        rows.append(f"| `{cls.type_name}` | {' | '.join(cells)} |")
    return "| type | keys | what | exact or bound |\n|---|---|---|---|\n" + "\n".join(rows) + "\n"


def node_names(module: str, left_out: str) -> str:
    """The module's node type names in prose ("rounded box"), less those named with a minus."""
    skip = {name.lstrip("-") for name in left_out.split()}
    return ", ".join(cls.type_name.replace("_", " ") for cls in node_types(module) if cls.type_name not in skip)


def sync(text: str) -> str:
    def replace(match: re.Match) -> str:
        language, body = excerpt(match.group(2), match.group(3))
        return f"{match.group(1)}```{language}\n{body}```\n{match.group(4)}"

    def replace_list(match: re.Match) -> str:
        return f"{match.group(1)}{exercise_list(int(match.group(2)))}{match.group(3)}"

    def replace_table(match: re.Match) -> str:
        return f"{match.group(1)}{node_table(match.group(2))}{match.group(3)}"

    def replace_names(match: re.Match) -> str:
        return f"{match.group(1)}{node_names(match.group(2), match.group(3))}{match.group(4)}"

    text = EXERCISES.sub(replace_list, BLOCK.sub(replace, text))
    return NODE_NAMES.sub(replace_names, NODE_TABLE.sub(replace_table, text))


def documents() -> list[Path]:
    """Every file the excerpts, exercise lists and node tables are written into."""
    return [*sorted((ROOT / "lessons").glob("*/README.md")), ROOT / "README.md", ROOT / "scenes" / "README.md",
            ROOT / "docs" / "ARCHITECTURE.md"]


def main() -> int:
    check = "--check" in sys.argv
    stale = []
    for readme in documents():
        text = readme.read_text()
        fresh = sync(text)
        if fresh != text:
            stale.append(readme.relative_to(ROOT))
            if not check:
                readme.write_text(fresh)
    if check and stale:
        print("stale excerpts in: " + ", ".join(map(str, stale)) + " (run python tools/sync_excerpts.py)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
