"""raymarch study (error against run time) and over-relaxed sphere tracing."""

from __future__ import annotations

import csv
import math
import signal
import statistics
import subprocess
import sys
import time

import pytest
from conftest import ROOT, SCENES

from raymarch_core.checks.study import pareto
from raymarch_core.cli import main
from raymarch_core.compile import compile_distance
from raymarch_core.march import HIT, march, march_relaxed
from raymarch_core.render import Parts, render
from raymarch_core.scene import load_scene
from raymarch_core.sdf import Plane, Sphere

pytest.importorskip("moderngl")


def test_study_writes_csv_plot_and_table(tmp_path, capsys):
    """On a torus, which the march converges on (a sphere or a box, along.py steps onto exactly,
    whatever epsilon is)."""
    code = main(["study", str(SCENES / "lesson2" / "implicit_torus.toml"), "-o", str(tmp_path), "--size", "24x18",
                 "--knob", "epsilon=1e-2,1e-4", "--knob", "relaxation=1.0,1.5", "--knob", "resolution=16x12,24x18",
                 "--repeats", "1"])
    assert code == 0, capsys.readouterr().err
    rows = list(csv.DictReader((tmp_path / "study.csv").open()))
    assert len(rows) == 6 * 3  # 6 settings, 3 engines
    assert {r["engine"] for r in rows} == {"reference", "gl-single", "gl-double"}
    coarse = next(r for r in rows if r["knob"] == "epsilon" and r["value"] == "0.01" and r["engine"] == "reference")
    fine = next(r for r in rows if r["knob"] == "epsilon" and r["value"] == "0.0001" and r["engine"] == "reference")
    assert float(coarse["depth_p95"]) > 10 * float(fine["depth_p95"])  # epsilon really is the depth error
    assert float(coarse["mean_steps"]) < float(fine["mean_steps"])
    for r in rows:
        assert float(r["seconds"]) > 0 and math.isfinite(float(r["image_mean"]))
    assert (tmp_path / "study.png").stat().st_size > 10_000
    table = (tmp_path / "study.md").read_text()
    assert "| epsilon | 0.01 | reference |" in table and "mean steps vs plain" in table
    assert float(coarse["evaluations"]) < float(fine["evaluations"])  # a finer epsilon costs more evaluations
    assert "buys the most accuracy per unit of cost" in table


@pytest.mark.parametrize("knob,words", [
    ("sharpness=1,2", "NAME one of epsilon"),
    ("relaxation=2.5", "1 <= omega < 2"),
    ("epsilon=-1", ">= 0"),
    ("max_steps=0", "an integer >= 1"),
    ("resolution=64by48", "WIDTHxHEIGHT"),
    ("epsilon", "NAME=V1,V2"),
])
def test_study_refuses_unknown_knobs_and_out_of_range_values(tmp_path, capsys, knob, words):
    out = tmp_path / "s"
    assert main(["study", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(out), "--knob", knob]) == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_an_interrupted_sweep_keeps_its_rows(tmp_path):
    process = subprocess.Popen(
        [sys.executable, "-m", "raymarch_core", "study", str(SCENES / "lesson4" / "mirrors.toml"), "-o",
         str(tmp_path), "--size", "48x36", "--engine", "reference", "--workers", "1"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    csv_path = tmp_path / "study.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not csv_path.exists() or len(csv_path.read_text().splitlines()) < 3):
        time.sleep(0.2)
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=30)
    assert process.returncode == 130
    rows = list(csv.DictReader(csv_path.open()))
    assert len(rows) >= 2 and all(r["seconds"] for r in rows)


def test_pareto_front():
    assert pareto([(1, 5), (2, 3), (3, 4), (4, 1), (0.5, 9)]) == [(0.5, 9), (1, 5), (2, 3), (4, 1)]


# --- over-relaxation -----------------------------------------------------------------

def test_relaxed_march_never_passes_through_a_surface():
    f = compile_distance(Sphere(center=(0.0, 0.0, 0.0), radius=1.0))
    for k in range(200):
        angle = 0.0015 * k  # from head-on to grazing
        o = (0.0, 0.0, 5.0)
        d = (math.sin(angle), 0.0, -math.cos(angle))
        plain = march(f, o, d, 512, 1e-6, 100.0)
        for omega in (1.2, 1.5, 1.9):
            relaxed = march_relaxed(f, o, d, 512, 1e-6, 100.0, omega=omega)
            assert relaxed[2] == plain[2]
            if plain[2] == HIT:
                assert abs(relaxed[0] - plain[0]) < 1e-5


def test_relaxation_saves_steps_along_a_grazing_plane():
    f = compile_distance(Plane(normal=(0.0, 1.0, 0.0), offset=0.0))
    o, d = (0.0, 1.0, 0.0), (0.0, -math.sin(0.05), -math.cos(0.05))
    t0, steps0, hit0 = march(f, o, d, 4096, 1e-5, 100.0)
    t1, steps1, hit1 = march_relaxed(f, o, d, 4096, 1e-5, 100.0, omega=1.8)
    assert hit0 == hit1 == HIT and abs(t0 - t1) < 1e-3
    assert steps1 < 0.6 * steps0


def test_relaxation_on_a_lesson_scene_keeps_the_image_and_saves_steps():
    from raymarch_core.checks.compare import compare_frames

    scene = load_scene(SCENES / "lesson3" / "shadows.toml").with_render(width=48, height=36)
    plain = render(scene, parts=Parts(plane_steps=False))  # the lesson's loop (along.py's step saves more)
    relaxed = render(scene.with_render(relaxation=1.4), workers=1)
    assert statistics.mean(relaxed.channel("steps")) < 0.9 * statistics.mean(plain.channel("steps"))
    comparison, _ = compare_frames(plain, relaxed)
    assert comparison.disagree_outside_band <= 0.03 * 48 * 36


def test_gl_relaxation_mirrors_the_reference():
    from raymarch_core.checks.compare import compare_frames
    from raymarch_core.engines.gl import render_gl

    scene = load_scene(SCENES / "lesson5" / "sphere_difference_cube.toml").with_render(width=48, height=36,
                                                                                         relaxation=1.5)
    reference, fast = render(scene, workers=1), render_gl(scene, "double")
    assert reference.channel("steps") == fast.channel("steps")
    comparison, _ = compare_frames(reference, fast, "double")
    assert comparison.passed


# --- the enhanced step ------------------------------------------------------------------

def test_the_enhanced_march_never_passes_through_a_surface():
    from raymarch_core.march import march_enhanced

    f = compile_distance(Sphere(center=(0.0, 0.0, 0.0), radius=1.0))
    for k in range(200):
        angle = 0.0015 * k  # from head-on to grazing
        o = (0.0, 0.0, 5.0)
        d = (math.sin(angle), 0.0, -math.cos(angle))
        plain = march(f, o, d, 512, 1e-6, 100.0)
        enhanced = march_enhanced(f, o, d, 512, 1e-6, 100.0)
        assert enhanced[2] == plain[2]
        if plain[2] == HIT:
            assert abs(enhanced[0] - plain[0]) < 1e-5


def test_the_enhanced_step_saves_steps_along_a_grazing_plane_and_beats_relaxation():
    from raymarch_core.march import march_enhanced

    f = compile_distance(Plane(normal=(0.0, 1.0, 0.0), offset=0.0))
    o, d = (0.0, 1.0, 0.0), (0.0, -math.sin(0.05), -math.cos(0.05))
    t0, steps0, hit0 = march(f, o, d, 4096, 1e-5, 100.0)
    t1, steps1, hit1 = march_enhanced(f, o, d, 4096, 1e-5, 100.0)
    relaxed = march_relaxed(f, o, d, 4096, 1e-5, 100.0, omega=1.6)
    assert hit0 == hit1 == HIT and abs(t0 - t1) < 1e-3
    assert steps1 < 0.6 * steps0 and steps1 < relaxed[1]


def test_gl_enhanced_step_mirrors_the_reference(tmp_path):
    from raymarch_core.checks.compare import compare_frames
    from raymarch_core.engines.gl import render_gl

    for name in ("lesson3/shadows", "lesson5/sphere_difference_cube"):
        scene = load_scene(SCENES / f"{name}.toml").with_render(width=48, height=36, enhanced_step=True)
        reference, fast = render(scene, workers=1), render_gl(scene, "double")
        assert reference.channel("steps") == fast.channel("steps"), name
        assert compare_frames(reference, fast, "double")[0].passed, name
    text = (SCENES / "lesson3" / "shadows.toml").read_text().replace("[render]", "[render]\nenhanced_step = 1")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["check", str(bad)]) == 2


def test_study_takes_the_enhanced_step_as_a_knob(tmp_path):
    """On a torus (no exact step along the ray, along.py: the march converges on it)."""
    assert main(["study", str(SCENES / "lesson2" / "implicit_torus.toml"), "-o", str(tmp_path), "--size", "16x12",
                 "--knob", "enhanced_step=false,true", "--engine", "reference", "--repeats", "1"]) == 0
    rows = list(csv.DictReader((tmp_path / "study.csv").open()))
    assert [r["value"] for r in rows] == ["False", "True"]
    assert float(rows[1]["mean_steps"]) < float(rows[0]["mean_steps"])
    assert main(["study", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(tmp_path / "x"),
                 "--knob", "enhanced_step=maybe"]) == 2
