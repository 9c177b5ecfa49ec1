"""The reference marcher needs nothing outside the standard library."""

from __future__ import annotations

import ast
import subprocess
import sys

from conftest import ROOT

MARCHER = ["vec", "schema", "limits", "nodes", "sdf", "transform", "csg", "camera", "march", "light", "reflect",
           "scene", "compile", "render", "progress", "cli", "files", "paths", "engines/mesh", "engines/registry",
           "checks/analytic", "commands/common", "__init__", "spans", "node_types", "budget"]


def module_level(tree: ast.Module):
    """The statements that run on import (functions import their optional parts lazily)."""
    for node in tree.body:
        if isinstance(node, ast.If | ast.Try):
            yield from ast.walk(node)
        else:
            yield node


def test_marcher_modules_import_only_the_standard_library():
    for name in MARCHER:
        tree = ast.parse((ROOT / "raymarch_core" / f"{name}.py").read_text())
        for node in module_level(tree):
            if isinstance(node, ast.Import):
                modules = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                modules = [node.module]
            else:
                continue
            if isinstance(node, ast.ImportFrom) and node.module == "typing":
                continue
            for module in modules:
                top = module.split(".")[0]
                assert top in sys.stdlib_module_names, f"{name}.py imports {module}"


def test_rendering_a_frame_loads_no_numpy():
    code = (
        "import sys\n"
        "from raymarch_core.scene import load_scene\n"
        "from raymarch_core.render import render\n"
        "import raymarch_core.cli\n"
        "scene = load_scene('scenes/lesson4/mirrors.toml').with_render(width=8, height=6)\n"
        "frame = render(scene, workers=1)\n"
        "assert len(frame.data) == 8 * 6 * 6\n"
        "loaded = sorted(m for m in ('numpy', 'OpenImageIO', 'moderngl') if m in sys.modules)\n"
        "print(loaded)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
