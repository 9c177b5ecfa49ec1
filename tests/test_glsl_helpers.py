"""GLSL helpers are named atoms: each is written once per shader, after the helpers it needs,
whichever node types meet in a scene (a twist and a cylinder once defined sd_cylinder twice).

Every pair of node types (one example each) is generated in float, double and the live page's
variant and checked for a function defined twice; every operator over every shape, and every
example, together in one scene, compiles in float and double through moderngl; a twist with a
cylinder renders in both engines under the parity rule and compiles in Chromium's WebGL2."""

from __future__ import annotations

import copy
import itertools
import json
import re
import time

import pytest
from registry import CAMERA, ONE_CHILD, SHAPES, example_table, over

from raymarch_core.checks.compare import compare_frames
from raymarch_core.engines.glsl import generate
from raymarch_core.engines.glsl.live import Setting, page_source, resolve
from raymarch_core.nodes import NODE_TYPES, Helper, helper_order
from raymarch_core.render import render
from raymarch_core.scene import scene_from_dict

DEFINITION = re.compile(r"^(?:real|vec2r|vec3r|vec2|vec3|float|double|dvec3|dvec2|int|bool|void|Hit)\s+(\w+)\s*\(",
                        re.MULTILINE)
COMPILE_SECONDS = 120
"""The time budget of the two big compiles on llvmpipe (each takes a few seconds alone)."""


def scene_of(tables: list[dict], size: tuple[int, int] = (16, 12), shading: str = "lit"):
    data = {"format": 1, "camera": dict(CAMERA), "render": {"width": size[0], "height": size[1], "shading": shading},
            "lights": [{"type": "directional", "direction": [-0.5, -1.0, -0.6]}], "objects": tables}
    return scene_from_dict(data, "helpers.toml")


def placed(table: dict, k: int) -> dict:
    """The table moved along x, so the objects of one scene stand side by side."""
    return dict(table, translate=[1.5 * k - 3.0, 0.0, 0.0])


def defined_twice(source: str) -> list[str]:
    names = DEFINITION.findall(source)
    return sorted({n for n in names if names.count(n) > 1})


PAIRS = list(itertools.combinations_with_replacement(sorted(NODE_TYPES), 2))


@pytest.mark.parametrize("first,second", PAIRS, ids=[f"{a}+{b}" for a, b in PAIRS])
def test_every_pair_of_node_types_defines_each_function_once(first, second):
    scene = scene_of([placed(example_table(first, 0, False), 0), placed(example_table(second, 0, False), 1)])
    live = resolve(page_source(scene, Setting.of(scene)))  # the page's #if branches as compiled
    for source in (generate(scene, "single"), generate(scene, "double"), live):
        assert defined_twice(source) == [], f"{first} + {second}: defined twice: {defined_twice(source)}"


def loads(table: dict) -> bool:
    from raymarch_core.schema import SceneError

    try:
        scene_of([table])
    except SceneError:  # a twist, bend or repeat of a plane: refused, it has no bounds
        return False
    return True


def test_every_operator_over_every_shape_compiles_together_in_float_and_double():
    from raymarch_core.engines.gl import FP64, context, forget_programs, program

    tables = [over(op, shape) for op in ONE_CHILD for shape in SHAPES if loads(over(op, shape))]
    assert len(tables) >= len(ONE_CHILD) * (len(SHAPES) - 1)  # all but an unbounded plane under some
    tables += [example_table(name, k, False) for name, cls in NODE_TYPES.items() for k in range(len(cls.EXAMPLES))]
    scene = scene_of([placed(t, k % 7) for k, t in enumerate(tables)], shading="flat")  # the SDF inlined twice
    started = time.monotonic()
    precisions = ["single"] + (["double"] if FP64 in context().extensions else [])
    for precision in precisions:
        source = generate(scene, precision)
        assert defined_twice(source) == []
        program(source)
        forget_programs()
    assert time.monotonic() - started < COMPILE_SECONDS * len(precisions)


TWIST_CYLINDER = [{"type": "twist", "axis": "y", "rate": 40.0, "children": [
    {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.3, 0.6, 0.3]}]},
                  {"type": "cylinder", "center": [1.0, 0.0, 0.0], "radius": 0.3, "half_height": 0.5}]


def test_a_twist_and_a_cylinder_render_in_both_engines_under_the_parity_rule():
    from raymarch_core.engines.gl import render_gl

    scene = scene_of(copy.deepcopy(TWIST_CYLINDER), (64, 48))
    comparison, _ = compare_frames(render(scene, workers=1), render_gl(scene), "single")
    assert comparison.passed, comparison.report()


def test_a_twist_and_a_cylinder_compile_in_the_live_pages_webgl2():
    from raymarch_core.checks.browser import Browser, chromium

    if not chromium():
        pytest.fail("chromium is missing: apt-get install chromium (tools/install-system.sh does)")
    scene = scene_of(copy.deepcopy(TWIST_CYLINDER), (64, 48))
    source = page_source(scene, Setting.of(scene))
    with Browser() as browser:
        browser.goto("about:blank")
        log = browser.evaluate(
            "(() => { const gl = document.createElement('canvas').getContext('webgl2');"
            " const s = gl.createShader(gl.FRAGMENT_SHADER);"
            f" gl.shaderSource(s, {json.dumps(source)}); gl.compileShader(s);"
            " return gl.getShaderParameter(s, gl.COMPILE_STATUS) ? 'compiled' : gl.getShaderInfoLog(s); })()")
    assert log == "compiled", log


def test_helpers_come_once_and_after_what_they_need():
    base = Helper("base", "void base() {}\n")
    top = Helper("top", "void top() { base(); }\n", (base,))
    assert [h.name for h in helper_order([top, base, top])] == ["base", "top"]
    with pytest.raises(AssertionError, match="both named 'base'"):
        helper_order([base, Helper("base", "void base() { }\n")])
