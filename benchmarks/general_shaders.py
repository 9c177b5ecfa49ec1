"""The unspecialised shaders: the baselines benchmarks/gl_speed.py measures the specialised
one against.  They render the same image (tests/test_gl.py checks it), with every feature
compiled in and picked at run time:

* ``Branching``: by uniforms, with ``if``s;
* ``Eager``: every stage computed on every hit, then one kept.

Each is a variant of raymarch_core.engines.glsl.Generator that answers its questions otherwise;
neither is part of the product, so they live here.
"""

from __future__ import annotations

from raymarch_core.engines.glsl import Generator
from raymarch_core.engines.glsl.templates import HARD_SHADOW, HIT_COLOURS, MARCH, MARCH_RELAXED, SOFT_SHADOW

GENERAL_UNIFORMS = """
uniform int u_shading;      // 0 mask, 1 depth, 2 steps, 3 flat, 4 normals, 5 lit
uniform int u_shadows;      // 0 none, 1 hard, 2 soft
uniform bool u_relative;
uniform int u_max_bounces;
#define MAX_BOUNCES u_max_bounces
#define THRESHOLD (u_relative ? u_epsilon * t_before + u_epsilon * t : u_epsilon)
#define EPSILON_AT_HIT (u_relative ? u_epsilon * path : u_epsilon)
"""


GENERAL_SHADOW = """
real shadow(vec3r o, vec3r l, real t_max, real delta) {
    if (u_shadows == 1) return hard_shadow(o, l, t_max, delta);
    if (u_shadows == 2) return soft_shadow(o, l, t_max, delta);
    return real(1.0);
}
"""


GENERAL_HIT_COLOUR = {"branching": """
vec3r hit_colour(vec3r o, vec3r d, vec3r p, Hit hit) {
    if (u_shading == 0) return vec3r(1.0);
    if (u_shading == 1) return vec3r(u_focus / (u_focus + hit.t));
    if (u_shading == 2) return vec3r(real(hit.steps) / real(MAX_STEPS));
    if (u_shading == 3) return MAT_ALBEDO[scene_material(p)];
    if (u_shading == 4) return shade_normal(estimate_normal(p, -d));
    return follow_mirrors(o, d, hit.t);
}
""", "eager": """
vec3r hit_colour(vec3r o, vec3r d, vec3r p, Hit hit) {
    vec3r all[6] = vec3r[6](vec3r(1.0), vec3r(u_focus / (u_focus + hit.t)),
                            vec3r(real(hit.steps) / real(MAX_STEPS)), MAT_ALBEDO[scene_material(p)],
                            shade_normal(estimate_normal(p, -d)), follow_mirrors(o, d, hit.t));
    return all[u_shading];
}
"""}




GENERAL_SETTINGS = {"u_shading": ("mask", "depth", "steps", "flat", "normals", "lit"),
                    "u_shadows": ("none", "hard", "soft")}



class Branching(Generator):
    KIND = "branching"

    def needs(self, part: str) -> bool:
        return True

    @property
    def has_shadows(self) -> bool:
        return True

    @property
    def has_mirrors(self) -> bool:
        return True

    @property
    def has_specular(self) -> bool:
        return True

    def settings(self) -> list[str]:
        return [f"const int MAX_STEPS = {self.scene.render.max_steps};\n", GENERAL_UNIFORMS]

    def march(self) -> str:
        return self.along_or(MARCH, "d") if self.steps_along else MARCH_RELAXED  # along.py: the scene's floors

    def shadow_parts(self) -> list[str]:
        return [self.along_or(HARD_SHADOW, "l").replace("real shadow(", "real hard_shadow("),
                self.along_or(SOFT_SHADOW, "l", "everywhere").replace("real shadow(", "real soft_shadow("),
                GENERAL_SHADOW, self.shadow_reach(False)]

    def shadow_reach(self, soft: bool) -> str:
        return "#define SHADOW_REACH t_max\n"  # no per-scene escape (escape.py): a shadow ray marches to the light

    def hit_and_miss(self, lit_colour: str) -> tuple[str, str]:
        return "hit_colour(o, d, p, hit)", f"(u_shading == 2 ? {HIT_COLOURS['steps']} : u_background)"

    def source(self) -> str:
        text = super().source()
        return text.replace("void main()", GENERAL_HIT_COLOUR[self.KIND] + "\nvoid main()", 1)

    @staticmethod
    def uniforms(scene) -> dict:
        r = scene.render
        return {"u_shading": GENERAL_SETTINGS["u_shading"].index(r.shading),
                "u_shadows": GENERAL_SETTINGS["u_shadows"].index(r.shadows if scene.lights else "none"),
                "u_relative": r.relative_epsilon, "u_max_bounces": r.max_bounces}


class Eager(Branching):
    KIND = "eager"


VARIANTS = {"branching": Branching, "eager": Eager}
