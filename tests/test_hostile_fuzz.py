"""Every real scene (the lessons', the gallery's, lesson 6's, the stress suite's), mutated as an
attacker would: only the loader's own error is raised, and every scene the loader accepts goes
through check, renders at 4x3 in both engines, and (every 4th) meshes at a coarse tolerance,
each finishing or refused in one clean line (a work budget, a gl limit, a mesh face).

The suite runs a fixed-seed sample; the full run (20,000 cases, docs/RELIABILITY.md) is

    RAYMARCH_FUZZ_CASES=20000 python -m pytest tests/test_hostile_fuzz.py -n 2
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import random
import re
import tomllib
from pathlib import Path

import pytest
from test_fuzz_loader import paths  # the key paths of a nested value

from raymarch_core import limits
from raymarch_core.render import render
from raymarch_core.scene import Scene, loads_scene, scene_from_dict
from raymarch_core.schema import SceneError

ROOT = Path(__file__).resolve().parent.parent
SCENE_FILES = sorted((ROOT / "scenes").glob("*/*.toml"))
CASES = int(os.environ.get("RAYMARCH_FUZZ_CASES", "400"))
CHUNKS = 8

HOSTILE_NUMBERS = [10**400, -(10**400), 2**63, 2**31, -(2**31), 1e308, -1e308, 5e-324, -5e-324, 1e-310,
                   math.nan, math.inf, -math.inf, 0, 0.0, -0.0, -1, 1e18, 1e19, -1e18, 1e-18, 1e-19, 3.5e38]
HOSTILE_TEXT = ["1e308", "-1e308", "nan", "inf", "-inf", "9" * 400, "5e-324", "-0.0", "0x7fffffff", "1e-40",
                "18446744073709551616", "1_000_000_000"]
HOSTILE_VALUES = ["\x1b[2J\x1b[Hfake output", "", [], {}, True, [1e308, 1e308, 1e308], [5e-324, 0.0, 0.0],
                  [0.0, 0.0, 0.0], "sphere", "union", [[[[[[1.0]]]]]]]


def sphere(rng: random.Random) -> dict:
    return {"type": "sphere", "center": [rng.uniform(-2, 2), 0.0, 0.0], "radius": rng.uniform(0.1, 1.0)}


def deep_csg(rng: random.Random, depth: int) -> dict:
    node = sphere(rng)
    for _ in range(depth):
        node = {"type": rng.choice(["union", "intersection", "difference"]), "children": [node, sphere(rng)]}
    return node


def wide_csg(rng: random.Random, width: int) -> dict:
    return {"type": rng.choice(["union", "intersection"]), "smooth": rng.choice([0.0, 0.1]),
            "children": [sphere(rng) for _ in range(width)]}


def mutate_dict(data: dict, rng: random.Random) -> dict:
    data = copy.deepcopy(data)
    for _ in range(rng.randint(1, 3)):
        if not isinstance(data.get("objects", []), list):
            data["objects"] = []
        kind = rng.random()
        if kind < 0.08:
            data["objects"] = [*data.get("objects", []), deep_csg(rng, rng.choice([10, 63, 70, 400]))]
            continue
        if kind < 0.14:
            data["objects"] = [*data.get("objects", []), wide_csg(rng, rng.choice([9, 300, 1200]))]
            continue
        if kind < 0.18:
            data["objects"] = [sphere(rng) for _ in range(rng.choice([50, 999, 1001, 2500]))]
            continue
        candidates = [p for p in paths(data) if p]
        path = rng.choice(candidates)
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        action = rng.random()
        if action < 0.6:  # copied: a shared list appended to itself would make a cycle no TOML can
            parent[path[-1]] = copy.deepcopy(rng.choice(HOSTILE_NUMBERS if rng.random() < 0.7 else HOSTILE_VALUES))
        elif action < 0.75:
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[rng.choice(["radius", "\x1b[31mred", "children", "smooth", "scale"])] = rng.choice(HOSTILE_NUMBERS)
        else:
            parent.append(rng.choice(HOSTILE_NUMBERS))
    return data


NUMBER = re.compile(r"(?<![\w.])-?\d+(\.\d+)?(e-?\d+)?(?![\w.])")


def mutate_text(text: str, rng: random.Random) -> str:
    kind = rng.random()
    if kind < 0.6:
        found = list(NUMBER.finditer(text))
        for match in rng.sample(found, min(len(found), rng.randint(1, 3))):
            text = text[:match.start()] + rng.choice(HOSTILE_TEXT) + text[match.end():]
            found = list(NUMBER.finditer(text))
        return text
    if kind < 0.75:
        depth = rng.choice([100, 3000])
        return text + "\n[extra]\nv = " + "[" * depth + "1" + "]" * depth + "\n"
    if kind < 0.85:
        return text[: rng.randrange(len(text) + 1)]
    if kind < 0.93:
        depth = rng.choice([80, 2000])
        return text + "\n[[objects]]\n" + "x = " + "{ a = " * depth + "1" + " }" * depth + "\n"
    lines = text.splitlines()
    k = rng.randrange(len(lines))
    return "\n".join([*lines[:k], lines[k], *lines[k:]])


def cases(chunk: int):
    rng = random.Random(1000 + chunk)
    texts = {p: p.read_text() for p in SCENE_FILES}
    dicts = {p: tomllib.loads(t) for p, t in texts.items()}
    for _ in range(CASES // CHUNKS):
        path = rng.choice(SCENE_FILES)
        if rng.random() < 0.6:
            yield path.name, ("dict", mutate_dict(dicts[path], rng))
        else:
            yield path.name, ("text", mutate_text(texts[path], rng))


MESH_EVERY = 4
"""A capped mesh (tolerance 1e-2) of every 4th accepted case: the mesh face meets the fuzz too."""
MESH_CAP = "5000000"
"""The work budget the fuzz's meshes run under (RAYMARCH_MAX_EVALUATIONS, about a second of level
set): a smooth union of 1,200 spheres would take an hour of pure-Python level set, and is
refused in one line instead, which is one of the outcomes the fuzz allows."""
GL_CAP = "2000"
"""The shader limit the fuzz's gl renders run under (RAYMARCH_MAX_SHADER, a few seconds of
llvmpipe compile): 999 spheres, 8,000 node copies, compile for one to three minutes, within
the default limit; tests/test_hostile.py renders such a scene once, the fuzz refuses it."""


def clean_refusal(err: Exception, name: str) -> bool:
    """A refusal of a work budget, a gl limit or a mesh face: one line naming the file."""
    from raymarch_core.budget import BudgetError
    from raymarch_core.engines.gl import GLLimitError
    from raymarch_core.engines.mesh import MeshError

    text = str(err)
    return isinstance(err, BudgetError | GLLimitError | MeshError) and "\n" not in text and "\x1b" not in text \
        and (text.startswith(name) or isinstance(err, GLLimitError))


@contextlib.contextmanager
def capped(variable: str, value: str):
    """A limit of limits.py or budget.py lowered for the block (read at each check)."""
    before = os.environ.get(variable)
    os.environ[variable] = value
    try:
        yield
    finally:
        if before is None:
            del os.environ[variable]
        else:
            os.environ[variable] = before


def handles(scene: Scene, gl_ok: bool, mesh: bool) -> None:
    """check's summary, then 4x3 renders in both engines (max_steps and bounces capped; the
    gl shader under GL_CAP), then (with ``mesh``) the meshes under MESH_CAP: each finishes or
    is cleanly refused."""
    from raymarch_core.commands.check import summary

    assert summary(scene).startswith(scene.source)
    small = scene.with_render(width=4, height=3, max_steps=min(scene.render.max_steps, 48),
                              max_bounces=min(scene.render.max_bounces, 2))
    frame = render(small, workers=1)
    assert len(frame.data) == 4 * 3 * 6
    if gl_ok:
        from raymarch_core.engines import gl

        with capped("RAYMARCH_MAX_SHADER", GL_CAP):
            gl.render_gl(small, "single")
        gl.forget_programs()
    if mesh:
        import manifold3d

        from raymarch_core.engines.mesh import build_scene

        with capped("RAYMARCH_MAX_EVALUATIONS", MESH_CAP):
            build_scene(scene, manifold3d, 1e-2)


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_mutated_real_scenes(chunk: int) -> None:
    try:
        from raymarch_core.engines.gl import context

        context()
        gl_ok = True
    except Exception:  # pragma: no cover - the gl tests report a missing EGL themselves
        gl_ok = False
    accepted = refused = later = 0
    for name, (kind, value) in cases(chunk):
        try:
            scene = scene_from_dict(value, name) if kind == "dict" else loads_scene(value, name)
        except SceneError as err:
            refused += 1
            message = str(err)
            assert message.startswith(name + ": ") and "\n" not in message and "\x1b" not in message
            continue
        accepted += 1
        try:
            handles(scene, gl_ok, mesh=accepted % MESH_EVERY == 0)
        except Exception as err:
            if clean_refusal(err, name):
                later += 1
                continue
            pytest.fail(f"{name} ({kind} mutation) was accepted but failed: {type(err).__name__}: {err}")
    assert accepted + refused == CASES // CHUNKS
    assert refused > 0 and accepted > 0  # the mutations reach both outcomes
    assert later < accepted, "most accepted scenes finish"


def test_the_limits_are_stated_and_raisable(monkeypatch) -> None:
    monkeypatch.setenv("RAYMARCH_MAX_STEPS", "10")
    assert limits.STEPS.value == 10 and "RAYMARCH_MAX_STEPS" in limits.STEPS.advice()
    monkeypatch.setenv("RAYMARCH_MAX_STEPS", "many")
    assert limits.STEPS.value == limits.STEPS.default
