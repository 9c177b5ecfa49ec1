"""The double-precision rules of the GLSL (engines/glsl/templates.py's docstring): no
transcendental call, and no long decimal literal that float and double would round apart.

Checked over every template, every helper of every node type, and the faces' generated code
(every registry example, in one double-precision shader)."""

from __future__ import annotations

import re
import struct

from registry import CAMERA, example_table

from raymarch_core import csg, cull, escape, operators
from raymarch_core.engines.glsl import generate, templates
from raymarch_core.engines.glsl.tree import Literals
from raymarch_core.nodes import NODE_TYPES
from raymarch_core.scene import scene_from_dict

LITERAL = re.compile(r"(?<![\w.])(\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
TRANSCENDENTAL = re.compile(r"\b(sin|cos|tan|asin|acos|atan|exp|log|exp2|log2)\s*\(")
EXEMPT = {"0.6366197723675814": "2 / pi picks the quadrant in SIN_COS: either rounding gives the same sin and cos"}


def code(text: str) -> str:
    """The GLSL without its comments (a comment may name the Python it mirrors)."""
    return re.sub(r"//[^\n]*", "", re.sub(r"/\*.*?\*/", "", text, flags=re.S))


def sources() -> dict[str, str]:
    found = {f"templates.{k}": v for k, v in vars(templates).items() if isinstance(v, str) and k.isupper()}
    found.update({"escape.GLSL": escape.GLSL, "cull.GLSL_BOUND": cull.GLSL_BOUND, "csg.GLSL_SMIN": csg.GLSL_SMIN,
                  "operators.GLSL_SIN_COS": operators.GLSL_SIN_COS})
    tables = [dict(example_table(name, k, True)) for name, cls in NODE_TYPES.items() for k in range(len(cls.EXAMPLES))]
    scene = scene_from_dict({"format": 1, "camera": dict(CAMERA), "objects": tables}, "rules.toml")
    for node in (n for obj in scene.objects for n in obj.walk()):
        for helper in node.glsl_helpers(Literals(double=True)):
            found[f"helper {helper.name}"] = helper.source
    found["the generated faces"] = generate(scene, "double").split("real scene_sdf", 1)[0]
    return found


def significant_digits(literal: str) -> int:
    mantissa = literal.lower().split("e")[0].replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) or 1


def float_exact(value: float) -> bool:
    return struct.unpack("f", struct.pack("f", value))[0] == value


def test_no_transcendental_call_in_any_glsl():
    bad = [(name, m.group(1)) for name, text in sources().items() for m in TRANSCENDENTAL.finditer(code(text))]
    assert bad == [], f"double has no such function: {bad}"


def test_every_long_literal_is_float_exact():
    bad = []
    for name, text in sources().items():
        for match in LITERAL.finditer(code(text)):
            literal = match.group(0)
            if significant_digits(literal) > 8 and not float_exact(float(literal)) and match.group(1) not in EXEMPT:
                bad.append(f"{name}: {literal}")
    assert bad == [], "float and double round these apart: " + ", ".join(bad)


def test_the_check_finds_a_planted_literal():
    planted = "real third = 0.3333333333333333;  // 1 / 3\n"
    assert [m.group(0) for m in LITERAL.finditer(code(planted))
            if significant_digits(m.group(0)) > 8 and not float_exact(float(m.group(0)))] == ["0.3333333333333333"]
    assert TRANSCENDENTAL.search(code("real s = sin(x);")) and not TRANSCENDENTAL.search(code("// sin(x)"))
