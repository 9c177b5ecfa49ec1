"""Keep the code excerpts of the lesson READMEs equal to the source.

    python tools/sync_excerpts.py          rewrite every excerpt from the source
    python tools/sync_excerpts.py --check  exit 1 (and say where) if one is stale

An excerpt is written in a README as

    <!-- excerpt: raymarch_core/march.py march -->
    ```python
    ...
    ```
    <!-- /excerpt -->

naming a file and a top-level function, class or constant in it. A constant that
holds GLSL (a string) is shown as its text, in a ```glsl block.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BLOCK = re.compile(r"(<!-- excerpt: (\S+) (\w+) -->\n)```\w*\n.*?```\n(<!-- /excerpt -->)", re.S)


def excerpt(path: str, name: str) -> tuple[str, str]:
    """(language, text) of a top-level definition or a constant's string value."""
    source = (ROOT / path).read_text()
    for node in ast.parse(source).body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and node.name == name:
            start = min([node.lineno] + [d.lineno for d in node.decorator_list])
            return "python", "\n".join(source.splitlines()[start - 1:node.end_lineno]) + "\n"
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            import importlib

            sys.path.insert(0, str(ROOT))
            module = importlib.import_module(path.removesuffix(".py").replace("/", "."))
            value = getattr(module, name)
            if isinstance(value, str):
                return "glsl", value.strip("\n") + "\n"
    raise SystemExit(f"{path}: no top-level {name}")


def sync(text: str) -> str:
    def replace(match: re.Match) -> str:
        language, body = excerpt(match.group(2), match.group(3))
        return f"{match.group(1)}```{language}\n{body}```\n{match.group(4)}"

    return BLOCK.sub(replace, text)


def main() -> int:
    check = "--check" in sys.argv
    stale = []
    for readme in sorted((ROOT / "lessons").glob("*/README.md")):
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
