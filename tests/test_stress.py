"""The stress suite at a small size: every case's check, on every engine, and no NaN anywhere."""

from __future__ import annotations

import pytest

from raymarch_core.checks.stress import CASES, ENGINES, STRESS_DIR, run_case
from raymarch_core.cli import main

pytest.importorskip("moderngl")


def test_every_stress_case_has_a_scene_and_every_scene_a_case():
    assert {p.stem for p in STRESS_DIR.glob("*.toml")} == {c.name for c in CASES}
    for path in STRESS_DIR.glob("*.toml"):
        header = path.read_text().splitlines()[0]
        assert header.startswith("# Stress:"), path
        assert "Check:" in path.read_text(), path


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_stress_case(case, engine):
    row, _run = run_case(case, engine, (32, 24), workers=1)
    assert row.bad == 0, "NaN or infinite pixels"
    assert row.passed, row.detail


def test_stress_command_prints_the_table_and_writes_images(tmp_path, capsys):
    table = tmp_path / "STABILITY.md"
    code = main(["stress", "-o", str(tmp_path / "out"), "--size", "16x12", "--case", "thin_wall",
                 "--case", "epsilon_0", "--markdown", str(table)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "6 of 6 checks passed" in out
    assert (tmp_path / "out" / "thin_wall-gl-single.png").exists()
    text = table.read_text()
    assert "| thin_wall | reference | 0 |" in text and "| epsilon_0 | gl-double | 0 |" in text


@pytest.mark.parametrize("args,words", [
    (["--case", "no_such_case"], "expected one of grazing_plane"),
    (["--engine", "vulkan"], "expected one of reference, gl-single, gl-double"),
    (["--size", "0x10"], "positive"),
])
def test_stress_refuses_bad_options(tmp_path, capsys, args, words):
    assert main(["stress", "-o", str(tmp_path / "o"), *args]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
