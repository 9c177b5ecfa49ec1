"""The live shader of a workbook page: a scene's specialised shader in GLSL ES 3.00
(WebGL2, float only), with the settings a page may change written as ``#if`` blocks.

The page compiles ``source.replace(SETTINGS_MARK, defines(setting))``: the ``#define``
lines of the setting its buttons and sliders chose (its script writes the same lines as
``defines`` below), then the body.  Resolved by the preprocessor, that is line for line
the shader the gl engine compiles for the scene with that setting, past the header
(``resolve`` below; tests/test_live.py checks it for every lesson scene), so the page
and the gl engine agree by construction.

Continuous knobs stay uniforms, as in the gl engine (epsilon, normal_epsilon, the soft
shadow's k, the relaxation's omega, the camera).  What the specialised shader bakes in
becomes a define: the shading (``SHADING_LIT``...), the shadows (``SHADOWS_HARD``,
``SHADOWS_SOFT``), over-relaxation (``RELAXED``), the mirror loop (``MIRRORS``),
``MAX_STEPS`` and ``MAX_BOUNCES``.  Only what the scene can use is written: a scene
without lights has no shadow code, one without a mirror no mirror loop.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ... import escape
from ...compile import used_materials
from ...scene import SHADINGS, Scene
from . import Generator, counts, reach
from .templates import (
    HARD_SHADOW,
    HIT_COLOURS,
    LIT_SURFACE,
    MAIN,
    MARCH,
    MARCH_ENHANCED,
    MARCH_RELAXED,
    RELAXED_HARD_SHADOW,
    RELAXED_SOFT_SHADOW,
    SOFT_SHADOW,
)

HEADER_ES = """#version 300 es
precision highp float;
precision highp int;
#define real float
#define vec2r vec2
#define vec3r vec3
"""

SETTINGS_MARK = "// SETTINGS: the page writes its #defines here\n"

VERTEX_SHADER_ES = """#version 300 es
void main() {  // one triangle that covers the screen
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""

NEEDS = {"material": ("flat", "lit"), "normal": ("normals", "lit"), "shade_normal": ("normals",), "lit": ("lit",)}
"""Which shadings use each part (Generator.needs)."""


@dataclass(frozen=True)
class Setting:
    """What a page's buttons and sliders choose, beyond the uniforms."""

    shading: str
    shadows: str
    relaxed: bool
    max_steps: int
    max_bounces: int

    @classmethod
    def of(cls, scene: Scene) -> Setting:
        r = scene.render
        return cls(r.shading, r.shadows, r.relaxation != 1.0, r.max_steps, r.max_bounces)


@dataclass(frozen=True)
class Options:
    """The settings a scene's page offers: every shading; shadows with lights; the mirror loop
    with a reflective material."""

    shadings: tuple[str, ...]
    shadows: tuple[str, ...]
    mirrors: bool

    @classmethod
    def of(cls, scene: Scene) -> Options:
        reflective = any(scene.materials[k].reflectivity > 0.0 for k in used_materials(scene))
        return cls(SHADINGS, ("none", "hard", "soft") if scene.lights else ("none",), reflective)


def mirrors_on(options: Options, setting: Setting) -> bool:
    """Generator.has_mirrors for the scene with this setting."""
    return options.mirrors and setting.shading == "lit" and setting.max_bounces > 0


def defines(options: Options, setting: Setting) -> str:
    """The lines a page writes at SETTINGS_MARK (its script mirrors this function)."""
    lines = counts(setting.max_steps, setting.max_bounces if mirrors_on(options, setting) else None)
    lines += f"#define SHADING_{setting.shading.upper()}\n"
    if len(options.shadows) > 1:
        lines += f"#define SHADOWS_{setting.shadows.upper()}\n"
    if setting.relaxed:
        lines += "#define RELAXED\n"
    if mirrors_on(options, setting):
        lines += "#define MIRRORS\n"
    return lines


def _any(names) -> str:
    return " || ".join(f"defined({name})" for name in names)


def guard(condition: str, text: str, otherwise: str = "") -> str:
    return f"#if {condition}\n{text}" + (f"#else\n{otherwise}" if otherwise else "") + "#endif\n"


class LiveGenerator(Generator):
    """The Generator answering its questions for every setting of ``Options`` at once."""

    def __init__(self, scene: Scene) -> None:
        super().__init__(scene, "single")
        self.options = Options.of(scene)

    def header(self) -> str:
        return HEADER_ES

    def settings(self) -> list[str]:
        return [SETTINGS_MARK, *super().settings()[1:]]

    def needs(self, part: str) -> bool:
        return any(s in NEEDS[part] for s in self.options.shadings)

    def when(self, part: str, text: str, otherwise: str = "") -> str:
        using = [s for s in self.options.shadings if s in NEEDS[part]]
        if len(using) == len(self.options.shadings):
            return text
        return guard(_any(f"SHADING_{s.upper()}" for s in using), text, otherwise)

    @property
    def has_shadows(self) -> bool:
        return len(self.options.shadows) > 1

    @property
    def has_mirrors(self) -> bool:
        return self.options.mirrors

    def march(self) -> str:
        if self.scene.render.enhanced_step:  # the scene's own choice: a page does not switch it
            return MARCH_ENHANCED
        return guard("defined(RELAXED)", MARCH_RELAXED, self.along_or(MARCH, "d"))

    @property
    def steps_along(self) -> bool:
        """Whether some setting of the page steps along the half-spaces (``when_along`` says which)."""
        r = self.scene.render
        return self.split is not None and not (r.enhanced_step or r.relative_epsilon)

    def when_along(self, text: str, otherwise: str = "") -> str:
        if not self.steps_along:
            return otherwise
        return guard("defined(RELAXED) || defined(SHADING_STEPS)", otherwise, text)

    def shadow_parts(self) -> list[str]:
        if not self.has_shadows:
            return []
        parts = [guard("defined(SHADOWS_HARD)", guard("defined(RELAXED)", RELAXED_HARD_SHADOW,
                                                      self.along_or(HARD_SHADOW, "l"))),
                 guard("defined(SHADOWS_SOFT)", guard("defined(RELAXED)", RELAXED_SOFT_SHADOW,
                                                      self.along_or(SOFT_SHADOW, "l", "everywhere")))]
        way_out = escape.plan(self.scene)
        if way_out is not None:
            parts.append(f"#if defined(SHADOWS_SOFT)\n{self.shadow_escape(way_out, True)}"
                         f"#elif defined(SHADOWS_HARD)\n{self.when_along('', self.shadow_escape(way_out, False))}"
                         "#endif\n")
        parts.append(f"#if defined(SHADOWS_SOFT)\n{self.shadow_reach(True)}"
                     f"#elif defined(SHADOWS_HARD)\n{self.shadow_reach(False)}#endif\n")
        return parts


    def shadowed(self, text: str, otherwise: str = "") -> str:
        if not self.has_shadows:
            return otherwise
        return guard("defined(SHADOWS_HARD) || defined(SHADOWS_SOFT)", text, otherwise)

    def surface_parts(self, parts: list[str]) -> str:
        if not self.has_mirrors:
            parts.append(LIT_SURFACE)
            return "lit_surface(p, d, hit.t)"
        parts.append(guard("defined(MIRRORS)", self.mirrors(), LIT_SURFACE))
        return ""

    def main(self, lit_colour: str) -> str:
        def line(expression: str) -> str:
            return f"    vec3r colour = {expression};\n"

        hits = []
        for k, shading in enumerate(self.options.shadings):
            if shading != "lit":
                body = line(HIT_COLOURS[shading])
            elif self.has_mirrors:
                body = guard("defined(MIRRORS)", line("follow_mirrors(o, d, hit.t)"), line("lit_surface(p, d, hit.t)"))
            else:
                body = line(lit_colour)
            hits.append(f"#{'if' if k == 0 else 'elif'} defined(SHADING_{shading.upper()})\n{body}")
        steps = "        vec3r miss = " + HIT_COLOURS["steps"] + ";\n"
        background = "        vec3r miss = u_background;\n"
        escapes = self.ray_reach("PRIMARY_REACH", escape.for_rays(self.scene) is not None)
        primary = guard("defined(SHADING_STEPS)", reach("PRIMARY_REACH", False), escapes)
        text = primary + MAIN.replace("    vec3r colour = HIT_COLOUR;\n", "".join(hits) + "#endif\n")
        return text.replace("        vec3r miss = MISS_COLOUR;\n", guard("defined(SHADING_STEPS)", steps, background))


def live_source(scene: Scene) -> str:
    """The page's shader for the scene, with SETTINGS_MARK where its #defines go."""
    return LiveGenerator(scene).source()


def page_source(scene: Scene, setting: Setting) -> str:
    """What a page compiles for ``setting`` (the page's script builds the same text)."""
    return live_source(scene).replace(SETTINGS_MARK, defines(Options.of(scene), setting))


SWITCH = re.compile(r"#define (SHADING|SHADOWS)_[A-Z]+\n|#define (RELAXED|MIRRORS)\n")


def resolve(source: str) -> str:
    """The source as the preprocessor leaves it: the #if, #ifdef, #elif, #else and #endif
    of ``defined(NAME)`` conditions (joined by ||) resolved, and the switches' defines
    dropped; everything else, other #defines included, kept as it is."""
    defined: set[str] = set()
    out: list[str] = []
    stack: list[list[bool]] = []  # [this branch is on, some branch was taken]

    def on() -> bool:
        return all(frame[0] for frame in stack)

    def test(condition: str) -> bool:
        names = re.findall(r"defined\((\w+)\)", condition) or condition.split()
        return any(name in defined for name in names)

    for line in source.splitlines(keepends=True):
        word = line.split(None, 1)[0] if line.strip() else ""
        rest = line.strip()[len(word):].strip()
        if word in ("#if", "#ifdef"):
            taken = test(rest)
            stack.append([taken, taken])
        elif word == "#elif":
            frame = stack[-1]
            frame[0] = not frame[1] and test(rest)
            frame[1] = frame[1] or frame[0]
        elif word == "#else":
            frame = stack[-1]
            frame[0] = not frame[1]
            frame[1] = True
        elif word == "#endif":
            stack.pop()
        elif on():
            if word == "#define":
                defined.add(rest.split()[0])
                if SWITCH.fullmatch(line):
                    continue
            out.append(line)
    return "".join(out)


def as_scene(scene: Scene, setting: Setting) -> Scene:
    """The scene with a page's setting: what the gl engine would render for it."""
    omega = scene.render.relaxation if scene.render.relaxation != 1.0 else 1.5
    return scene.with_render(shading=setting.shading, shadows=setting.shadows, max_steps=setting.max_steps,
                             max_bounces=setting.max_bounces, relaxation=omega if setting.relaxed else 1.0)
