"""The work budget (raymarch_core/budget.py): one estimate per command, checked before any work.

Each refusal goes through a real process: exit 2, one line naming the limit's environment
variable, no output written, in about a second.  The estimates are checked against what the
nodes really do (the counted calls never pass a node's declared ``calls_per_child``), and the
defaults against the project's own scenes (every one passes at the largest image allowed)."""

from __future__ import annotations

import random
import time
from pathlib import Path

import pytest
from registry import registry_nodes
from test_hostile import HEAD, cli, lit_scene, one_clean_error

from raymarch_core import budget, limits
from raymarch_core.compile import compile_distance
from raymarch_core.nodes import Node
from raymarch_core.scene import load_scene, loads_scene

ROOT = Path(__file__).resolve().parent.parent
PROJECT_SCENES = sorted((ROOT / "scenes").rglob("*.toml"))


def refused(result) -> str:
    """The one error line, past the warnings (at most WARNINGS_SHOWN of them, and a count)."""
    from raymarch_core.commands.common import WARNINGS_SHOWN

    warnings = [line for line in result.stderr.splitlines() if line.startswith("raymarch: warning:")]
    assert len(warnings) <= WARNINGS_SHOWN + 1, result.stderr
    rest = "\n".join(line for line in result.stderr.splitlines() if not line.startswith("raymarch: warning:"))
    return one_clean_error(type(result)(result.args, result.returncode, result.stdout, rest))


def nested_repeats(depth: int, period: float = 1.0) -> str:
    """Repeats in repeats, each child wider than its cell: the cells multiply at every level."""
    node = '{type = "sphere", center = [0.0, 0.0, 0.0], radius = 0.3}'
    for _ in range(depth):
        node = f'{{type = "repeat", period = [{period}, 0.0, {period}], limit = [2, 0, 2], children = [{node}]}}'
    return HEAD.replace("format = 1\n", f"format = 1\nobjects = [{node}]\n")


def project_scene(path: Path):
    try:
        return load_scene(path)
    except Exception:  # the deliberately broken examples (scenes/bad)
        return None


@pytest.mark.parametrize("path", PROJECT_SCENES, ids=lambda p: str(p.relative_to(ROOT / "scenes")))
def test_every_project_scene_passes_the_budget_at_the_largest_image(path):
    scene = project_scene(path)
    if scene is None:
        pytest.skip("not a loadable scene")
    big = scene.with_render(width=4096, height=4096)
    for engine in ("reference", "gl-single"):
        budget.check_render(big, engine)
    assert budget.render_work(big) * 40 <= budget.EVALUATIONS.value * 1.01, "the default keeps its stated margin"


def counting(node: Node) -> tuple[object, list[int]]:
    """The node's SDF with each child's SDF counting its calls."""
    counts = [0] * len(node.children)

    def counted(k: int, f):
        def g(x, y, z):
            counts[k] += 1
            return f(x, y, z)
        return g

    children = tuple(counted(k, compile_distance(child)) for k, child in enumerate(node.children))
    return node.distance(children), counts


@pytest.mark.parametrize("name,node", registry_nodes(), ids=[n for n, _ in registry_nodes()])
def test_no_node_calls_a_child_more_often_than_it_declares(name, node):
    if not node.children:
        assert budget.evaluations(node) == 1.0
        return
    f, counts = counting(node)
    rng = random.Random(7)
    most = node.calls_per_child()
    for _ in range(200):
        before = list(counts)
        f(*(rng.uniform(-3.0, 3.0) for _ in range(3)))
        for k, (a, b) in enumerate(zip(before, counts, strict=True)):
            assert b - a <= most, f"{name}: child {k} was called {b - a} times in one evaluation; it declares {most}"


def test_a_wide_repeat_declares_every_cell_it_visits():
    scene = loads_scene(HEAD + '[[objects]]\ntype = "repeat"\nperiod = [1.0, 0.0, 1.0]\nlimit = [3, 0, 3]\n'
                        '[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.2\n')
    repeat = scene.objects[0]
    f, counts = counting(repeat)
    most = 0
    for i in range(40):  # across one cell: the bound is reached, not only respected
        before = counts[0]
        f(-0.5 + i / 40, 0.0, -0.5 + i / 40)
        most = max(most, counts[0] - before)
    assert most == repeat.calls_per_child() == 16


def test_nested_repeats_are_refused_before_any_work_by_render_and_compare(tmp_path):
    scene = tmp_path / "nested.toml"
    scene.write_text(nested_repeats(limits.DEPTH.value - 2))
    for command, out in (("render", ["-o", str(tmp_path / "x.png")]), ("compare", ["-o", str(tmp_path / "cmp")])):
        started = time.monotonic()
        result = cli(command, str(scene), *out, timeout=60)
        error = refused(result)
        assert "RAYMARCH_MAX_EVALUATIONS" in error and "objects[0] costs" in error, error
        assert time.monotonic() - started < 20, f"{command} refused only after {time.monotonic() - started:.0f} s"
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "cmp").exists()


def test_the_render_budget_is_one_limit_a_user_can_raise(tmp_path):
    scene = ROOT / "scenes" / "lesson1" / "sphere_mask.toml"
    work = budget.render_work(load_scene(scene).with_render(width=16, height=12))
    low = {"RAYMARCH_MAX_EVALUATIONS": str(int(work) - 1)}
    result = cli("render", str(scene), "-o", str(tmp_path / "x.png"), "--size", "16x12", env=low)
    assert "16x12 pixels" in one_clean_error(result) and not (tmp_path / "x.png").exists()
    enough = {"RAYMARCH_MAX_EVALUATIONS": str(int(work) + 1)}
    result = cli("render", str(scene), "-o", str(tmp_path / "x.png"), "--size", "16x12", env=enough)
    assert result.returncode == 0, result.stderr


def many_spheres(n: int, lights: int) -> str:
    text = lit_scene(lights).split("[[objects]]")[0].replace("[render]\n", "[render]\nwidth = 8\nheight = 6\n")
    text += '[materials.mirror]\nreflectivity = 0.5\n[[objects]]\ntype = "union"\nmaterial = "mirror"\n'
    for k in range(n):
        x, y = k % 30 * 0.2 - 3.0, k // 30 * 0.2
        text += f'[[objects.children]]\ntype = "sphere"\ncenter = [{x:.1f}, {y:.1f}, 0.0]\nradius = 0.1\n'
    return text


def test_a_shader_past_its_size_is_refused_for_gl_and_rendered_by_the_reference(tmp_path):
    scene = tmp_path / "many.toml"
    scene.write_text(many_spheres(limits.NODES.value - 1, limits.LIGHTS.value))
    loaded = load_scene(scene)
    assert budget.shader_size(loaded) > budget.SHADER.value
    started = time.monotonic()
    result = cli("render", str(scene), "-o", str(tmp_path / "x.png"), "--engine", "gl")
    error = one_clean_error(result)
    assert "RAYMARCH_MAX_SHADER" in error and "--engine reference" in error, error
    assert time.monotonic() - started < 30 and not (tmp_path / "x.png").exists()
    budget.check_render(loaded, "reference")  # the reference has no shader to compile


def test_the_study_counts_all_its_renders_before_the_first(tmp_path):
    scene = ROOT / "scenes" / "lesson1" / "sphere_mask.toml"
    one = budget.render_work(load_scene(scene).with_render(width=16, height=12))
    env = {"RAYMARCH_MAX_EVALUATIONS": str(int(one * 3))}  # each render fits; the sweep does not
    result = cli("study", str(scene), "--size", "16x12", "--engine", "reference", "-o", str(tmp_path / "study"),
                 env=env)
    error = one_clean_error(result)
    assert "this study's renders" in error and "the heaviest setting" in error, error
    assert not (tmp_path / "study" / "study.csv").exists()


def test_the_mesh_refuses_nested_repeats_before_building_any(tmp_path):
    scene = tmp_path / "nested.toml"
    scene.write_text(nested_repeats(5).replace("objects = [", 'objects = [{type = "round", radius = 0.05, '
                                                             'children = [').replace("]\n[camera]", "]}]\n[camera]", 1))
    assert load_scene(scene).objects[0].type_name == "round"
    started = time.monotonic()
    result = cli("mesh", str(scene), "-o", str(tmp_path / "x.glb"), timeout=60)
    error = refused(result)
    # the round samples its own box: the repeats below it are never meshed, and its grid, for a
    # box that holds 15,625 copies, is what is too large
    assert "objects[0]: its level set at this tolerance needs a grid of" in error, error
    assert time.monotonic() - started < 10 and not (tmp_path / "x.glb").exists()


def test_a_level_set_past_the_grid_limit_names_the_tolerance_that_fits_and_that_tolerance_works(tmp_path):
    scene = str(ROOT / "scenes" / "lesson5" / "smooth_blend.toml")
    env = {"RAYMARCH_MAX_MESH_GRID": "4096"}
    result = cli("mesh", scene, "-o", str(tmp_path / "x.stl"), env=env)
    error = one_clean_error(result)
    assert "objects[0]" in error and "RAYMARCH_MAX_MESH_GRID" in error, error
    fits = error.split("the finest --tolerance that fits is ")[1].split()[0].rstrip(";.")
    assert not (tmp_path / "x.stl").exists()
    result = cli("mesh", scene, "-o", str(tmp_path / "x.stl"), "--tolerance", fits, env=env)
    assert result.returncode == 0, result.stderr


def test_a_level_set_past_the_work_budget_is_refused_with_its_key_path(tmp_path):
    scene = str(ROOT / "scenes" / "lesson5" / "smooth_blend.toml")
    result = cli("mesh", scene, "-o", str(tmp_path / "x.stl"), "--tolerance", "1e-2",
                 env={"RAYMARCH_MAX_EVALUATIONS": "1000"})
    error = one_clean_error(result)
    # the smooth difference samples its own box: its smooth union's mesh is never built
    assert "objects[0]: its level set may take" in error and "RAYMARCH_MAX_EVALUATIONS" in error, error
