"""Every size key of every node type at its legal extremes (the reliability issue's sweep).

Each face ends in a result or one clean line, never an exception; ``compare`` may also end in
its FAIL verdict (exit 1, with its report and images), which at 1e18 in float32 is the truth.

Here: every case through the loader, ``check`` and the reference; the extreme ends (1e-18 and
1e18, on a scalar key or on all of a vector's components) through gl and the mesh; a few
through real processes.  The whole sweep, every case through every face, is

    .venv/bin/python benchmarks/extremes.py

(docs/RELIABILITY.md has its last counts)."""

from __future__ import annotations

import pytest
from extremes import outcome
from registry import extreme_scene, extreme_tables
from test_hostile import cli

CASES = extreme_tables()
ENDS = [(name, table) for name, table in CASES
        if ("[*]" in name or "[" not in name) and ("=1e-18" in name or "=1e+18" in name)]


def ids(cases):
    return [name for name, _ in cases]


@pytest.mark.parametrize("face", ["check", "reference"])
def test_every_case_loads_or_is_refused_and_checks_and_renders(face):
    bad = [(name, result) for name, table in CASES if (result := outcome(table, face)) not in ("ok", "refused")]
    assert not bad, "\n".join(f"{name}: {result}" for name, result in bad)
    assert sum(outcome(table, "loader") == "ok" for _, table in CASES) > 0.8 * len(CASES), "most cases are legal"


@pytest.mark.parametrize("face", ["gl", "mesh"])
@pytest.mark.parametrize("name,table", ENDS, ids=ids(ENDS))
def test_the_extreme_ends_draw_and_mesh_or_are_refused_in_one_line(name, table, face):
    result = outcome(table, face)
    assert result in ("ok", "refused"), f"{name} in {face}: {result}"


PROCESS_CASES = [next(case for case in ENDS if case[0].startswith(prefix))
                 for prefix in ("cone-0.height=1e+18", "ellipsoid-0.radii[*]=1e+18", "elongate-0.h[*]=1e+18",
                                "twist-1.rate=1e-18", "repeat-0.period[*]=1e-18")]
"""One of each class the first sweep found failing (ZeroDivisionError, a segfault, a GLSL int)."""


@pytest.mark.parametrize("name,table", PROCESS_CASES, ids=ids(PROCESS_CASES))
def test_extremes_through_render_compare_and_mesh_end_in_a_result_or_one_line(name, table, tmp_path):
    from test_registry import toml_of

    scene = tmp_path / "extreme.toml"
    data = extreme_scene(table, (8, 6))
    scene.write_text(f"format = 1\n[camera]\nposition = {data['camera']['position']}\n"
                     f"target = {data['camera']['target']}\n[render]\nwidth = 8\nheight = 6\n"
                     + toml_of(table, "objects"))
    for command, out in (("render", ["-o", str(tmp_path / "x.png")]), ("compare", ["-o", str(tmp_path / "cmp")]),
                         ("mesh", ["-o", str(tmp_path / "x.stl"), "--tolerance", "1e-2"])):
        result = cli(command, str(scene), *out, timeout=120)
        assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
        lines = [line for line in result.stderr.splitlines() if not line.startswith("raymarch: warning:")]
        if result.returncode == 2:
            assert len(lines) == 1 and str(scene) in lines[0], result.stderr
        elif command == "compare" and result.returncode == 1:  # a verdict, not a failure: float32 at 1e18
            assert "result       FAIL" in result.stdout and (tmp_path / "cmp" / "diff.png").exists(), result.stdout
        else:
            assert result.returncode == 0, f"{command}: {result.stderr}{result.stdout}"


@pytest.mark.parametrize("scale", [1e18, 1e-18])
def test_a_chain_of_scales_past_the_number_rule_is_refused_by_the_loader_for_compare(scale, tmp_path):
    node = '{type = "sphere", center = [0.0, 0.0, 0.0], radius = 1.0}'
    for _ in range(3):
        node = f'{{type = "mirror", axes = ["x"], scale = {scale!r}, children = [{node}]}}'
    scene = tmp_path / "chain.toml"
    scene.write_text(f"format = 1\nobjects = [{node}]\n[camera]\nposition = [0.0, 0.0, 5.0]\n"
                     "target = [0.0, 0.0, 0.0]\n[render]\nwidth = 8\nheight = 6\n")
    result = cli("compare", str(scene), "-o", str(tmp_path / "cmp"), timeout=60)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "objects[0].children[0].scale: the scales above and here multiply to" in result.stderr
    assert not (tmp_path / "cmp").exists()
