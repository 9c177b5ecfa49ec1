"""Scene -> one GLSL 330 fragment shader that mirrors the reference marcher.

Three parts: ``templates`` (the GLSL of each lesson's functions), ``tree`` (the scene's
nodes, each by its own GLSL face) and this module, which assembles them.

The shader is generated per scene and holds only what the scene uses: the helper
of each primitive type present, ``smin`` only with smooth CSG, the normal only
for normals/lit, the shadow march only with lights and shadows, the mirror loop
only with a reflective material and max_bounces > 0.  Each part below names the
Python function it mirrors, and computes the same expressions in the same order.

**Uniforms** (change without recompiling): the camera frame ``u_origin``,
``u_right``, ``u_up``, ``u_forward``, ``u_h`` = tan(fov/2), ``u_aspect``, ``u_focus``;
the image size ``u_size``; ``u_background``; and the march's numbers
``u_epsilon``, ``u_max_distance``, ``u_normal_epsilon``, ``u_soft_k``, ``u_relaxation``
(the over-relaxed loop is compiled in only when render.relaxation > 1).

**Constants** (baked into the source; a change recompiles): the geometry, the
transforms, the materials and the lights; and what shapes the code: the shading,
the shadow kind, relative or absolute epsilon, ``MAX_STEPS`` and ``MAX_BOUNCES``.

``precision="double"`` writes the same shader with ``double``/``dvec3`` (through
GL_ARB_gpu_shader_fp64) and double literals, for verification against float64.
"""

from __future__ import annotations

from ... import along, escape
from ...compile import scene_root, used_materials
from ...scene import Scene
from .templates import (
    BLINN_PHONG,
    CAMERA,
    COMMON,
    HARD_SHADOW,
    HEADER_DOUBLE,
    HEADER_SINGLE,
    HIT_COLOURS,
    LIT_SURFACE,
    MAIN,
    MARCH,
    MARCH_ENHANCED,
    MARCH_RELAXED,
    MIRRORS,
    NORMAL,
    OCCLUSION,
    OUTPUTS,
    POW_DOUBLE,
    POW_SINGLE,
    RELAXED_HARD_SHADOW,
    RELAXED_SOFT_SHADOW,
    SHADE_NORMAL,
    SOFT_SHADOW,
    SURFACE,
    THRESHOLD_ABSOLUTE,
    THRESHOLD_RELATIVE,
    UNIFORMS,
    VERTEX_SHADER,
)
from .tree import Literals, TreeWriter

PRECISIONS = ("single", "double")

__all__ = ["PRECISIONS", "VERTEX_SHADER", "Generator", "Literals", "generate"]


class Generator:
    """Writes the shader of one scene at one precision, keeping only what it uses.  The
    questions below (what the shading needs, which march, which shadows) are methods, so
    a variant can answer them otherwise (benchmarks/general_shaders.py does)."""

    def __init__(self, scene: Scene, precision: str = "single") -> None:
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        self.scene = scene
        self.precision = precision
        self.double = precision == "double"
        self.lit = Literals(self.double)
        self.root = scene_root(scene)
        self.tree = TreeWriter(scene, self.lit)
        self.split = along.split(scene)

    @staticmethod
    def uniforms(scene: Scene) -> dict:
        """Uniforms a variant adds to gl.set_uniforms' (none here)."""
        return {}

    # --- what this scene needs ------------------------------------------------------
    def needs(self, part: str) -> bool:
        """"material", "normal", "shade_normal" or "lit": whether the shading uses it."""
        shading = self.scene.render.shading
        return {"material": shading in ("flat", "lit"), "normal": shading in ("normals", "lit"),
                "shade_normal": shading == "normals", "lit": shading == "lit"}[part]

    @property
    def has_shadows(self) -> bool:
        return bool(self.scene.lights) and self.scene.render.shadows != "none"

    @property
    def has_mirrors(self) -> bool:
        r = self.scene.render
        mats = self.scene.materials
        return (r.shading == "lit" and r.max_bounces > 0
                and any(mats[k].reflectivity > 0.0 for k in used_materials(self.scene)))

    @property
    def has_specular(self) -> bool:
        return any(m.specular > 0.0 for m in self.scene.materials) and bool(self.scene.lights)

    def header(self) -> str:
        return HEADER_DOUBLE if self.double else HEADER_SINGLE

    def settings(self) -> list[str]:
        """The baked-in numbers and switches: max_steps, max_bounces, the epsilon rule."""
        r = self.scene.render
        parts = [counts(r.max_steps, r.max_bounces if self.has_mirrors else None)]
        threshold = THRESHOLD_RELATIVE if r.relative_epsilon else THRESHOLD_ABSOLUTE
        parts.append(f"#define THRESHOLD ({threshold})\n")
        if self.needs("lit"):
            parts.append(self.when("lit", f"#define EPSILON_AT_HIT "
                                          f"({'u_epsilon * path' if r.relative_epsilon else 'u_epsilon'})\n"))
        return parts

    def when(self, part: str, text: str, otherwise: str = "") -> str:
        """``text`` where the shading uses ``part`` (see ``needs``), else ``otherwise``: here the
        scene has one shading, so it is one or the other (glsl/live.py writes both, with #if)."""
        return text if self.needs(part) else otherwise

    def march(self) -> str:
        r = self.scene.render
        if r.enhanced_step:
            return MARCH_ENHANCED
        return MARCH_RELAXED if r.relaxation != 1.0 else self.along_or(MARCH, "d")

    @property
    def steps_along(self) -> bool:
        """Whether the march and shadows step along the top-level half-spaces and boxes (along.py)."""
        return along.applies(self.scene.render) and self.split is not None

    def along_or(self, template: str, ray: str, spans: str = "spans") -> str:
        """The plain loop ``template``, or its along.py form where the scene takes it, with the
        boxed objects' ``spans`` ("spans", or "everywhere" for a soft shadow)."""
        boxed = self.split is not None and bool(self.split.boxes)
        return self.when_along(along.glsl_loop(template, ray, spans if boxed else None), template)

    def when_along(self, text: str, otherwise: str = "") -> str:
        """``text`` where the scene steps along its half-spaces and boxes, else ``otherwise``."""
        return text if self.steps_along else otherwise

    def along_parts(self) -> str:
        """along_sdf (with the rest's union, a function of its own), or nothing."""
        if not self.steps_along:
            return ""
        rest = None if self.split.rest is None else self.tree.node_function(self.split.rest)
        return "".join(along.helpers(self.split)) + along.glsl(
            rest, [(self.tree.node_function(node), node, box) for node, box in self.split.boxes],
            [(self.tree.node_function(node), n) for node, n in self.split.planes], self.lit)

    @property
    def needs_slabs(self) -> bool:
        """Whether the shader writes escape.GLSL_BOX_EXIT: where along.py's spans or escape.py's
        box exits may test a box (a question of the scene, so every setting of a page agrees)."""
        way_out = escape.plan(self.scene)
        return bool(self.split is not None and self.split.boxes) or bool(way_out is not None and way_out.boxes)

    def shadow_parts(self) -> list[str]:
        if not self.has_shadows:
            return []
        hard = self.scene.render.shadows == "hard"
        if self.scene.render.relaxation != 1.0:
            parts = [RELAXED_HARD_SHADOW if hard else RELAXED_SOFT_SHADOW]
        else:
            parts = [self.along_or(HARD_SHADOW, "l") if hard else self.along_or(SOFT_SHADOW, "l", "everywhere")]
        way_out = escape.plan(self.scene)
        if way_out is not None:
            text = self.shadow_escape(way_out, not hard)
            parts.append(text if not hard else self.when_along("", text))
        return [*parts, self.shadow_reach(not hard)]

    def shadow_escape(self, way_out: escape.Plan, soft: bool) -> str:
        """escape.glsl for shadow rays."""
        return escape.glsl(way_out, soft, self.lit)

    def shadow_reach(self, soft: bool) -> str:
        """The #define of how far a shadow ray marches: to the light, or where it has left the
        scene (escape.py); a hard one that steps along the boxes and planes ends there already."""
        far = "#define SHADOW_REACH min(t_max, shadow_escape(origin, l, 0.25 * delta))\n"
        near = "#define SHADOW_REACH t_max\n"
        if escape.plan(self.scene) is None:
            return near
        return far if soft else self.when_along(near, far)

    def hit_and_miss(self, lit_colour: str) -> tuple[str, str]:
        """The colour expressions of a hit and of a miss (render._hit_colour)."""
        shading = self.scene.render.shading
        hit = lit_colour if shading == "lit" else HIT_COLOURS[shading]
        return hit, (HIT_COLOURS["steps"] if shading == "steps" else "u_background")

    # --- the whole shader ----------------------------------------------------------
    def source(self) -> str:
        parts = [self.header(), UNIFORMS, OUTPUTS, *self.settings(), COMMON]
        parts += self.tree.helpers()
        if self.needs_slabs:
            parts.append(escape.GLSL_BOX_EXIT)
        sdf = self.tree.scene_sdf(self.root)
        distance_functions = len(self.tree.functions)
        steps_along = self.along_parts()
        along_functions = self.tree.functions[distance_functions:]
        del self.tree.functions[distance_functions:]
        material = self.tree.scene_material(self.root) if self.needs("material") else ""
        parts += self.tree.functions[:distance_functions]
        parts.append(sdf)
        if material:
            parts.append(self.when("material", "".join(self.tree.functions[distance_functions:])
                                   + self.material_constants() + material))
        if steps_along:
            parts.append(self.when_along("".join(along_functions) + steps_along))
        parts += [self.camera(), *self.march_parts()]
        if self.needs("normal"):
            parts.append(self.when("normal", NORMAL))
        if self.needs("shade_normal"):
            parts.append(self.when("shade_normal", SHADE_NORMAL))
        lit_colour = ""
        if self.needs("lit"):
            lit = []
            lit_colour = self.lit_parts(lit)
            parts.append(self.when("lit", "".join(lit)))
        parts.append(self.main(lit_colour))
        return "".join(parts)

    def main(self, lit_colour: str) -> str:
        hit, miss = self.hit_and_miss(lit_colour)
        escapes = escape.for_rays(self.scene) is not None and self.scene.render.shading != "steps"
        return self.ray_reach("PRIMARY_REACH", escapes) + MAIN.replace("MISS_COLOUR", miss).replace("HIT_COLOUR", hit)

    # --- materials and lights as constants -----------------------------------------
    def material_constants(self) -> str:
        mats = self.scene.materials
        count = len(mats)

        def array(kind: str, name: str, values) -> str:
            return f"const {kind} {name}[{count}] = {kind}[{count}]({', '.join(values)});\n"

        n = self.lit.num
        return (array("vec3r", "MAT_ALBEDO", [self.lit.vec(m.color) for m in mats])
                + array("real", "MAT_AMBIENT", [n(m.ambient) for m in mats])
                + array("real", "MAT_DIFFUSE", [n(m.diffuse) for m in mats])
                + array("real", "MAT_SPECULAR", [n(m.specular) for m in mats])
                + array("real", "MAT_SHININESS", [n(m.shininess) for m in mats])
                + array("real", "MAT_REFLECTIVITY", [n(m.reflectivity) for m in mats]))

    def light_block(self, k: int, light) -> str:
        """One light of light.lit, unrolled; light.toward_light gives l and t_max."""
        if light.type == "directional":
            toward = self.lit.vec(tuple(-c for c in light.direction))
            find_l = f"        vec3r l = {toward};\n        real t_max = u_max_distance;\n"
        else:
            find_l = (f"        vec3r offset = {self.lit.vec(light.position)} - p;\n"
                      "        real t_max = length(offset);\n"
                      "        vec3r l = t_max == 0.0 ? vec3r(0.0) : offset / t_max;\n")
        return (f"    {{  // light {k}: {light.type}\n{find_l}"
                "        real n_dot_l = dot(n, l);\n"
                "        if (n_dot_l > 0.0) {\n"
                + self.shadowed("            real s = shadow(origin, l, SHADOW_REACH, delta);\n",
                                "            real s = 1.0;\n")
                + "            real spec = MAT_SPECULAR[m] > 0.0 ? "
                "MAT_SPECULAR[m] * blinn_phong(n, l, v, MAT_SHININESS[m]) : 0.0;\n"
                f"            real w = s * {self.lit.num(light.intensity)};\n"
                f"            colour += w * {self.lit.vec(light.color)} * "
                "(MAT_DIFFUSE[m] * albedo * n_dot_l + spec);\n"
                "        }\n    }\n")

    def ambient(self) -> str:
        """The ambient factor: the material's, times AO where the scene asks for it."""
        return "MAT_AMBIENT[m]" if self.scene.render.ambient_occlusion is None else "occlusion(p, n) * MAT_AMBIENT[m]"

    def occlusion_parts(self) -> list[str]:
        ao = self.scene.render.ambient_occlusion
        if ao is None:
            return []
        n = self.lit.num
        return [f"#define AO_SAMPLES {ao.samples}\n#define AO_STEP {n(ao.step)}\n"
                f"#define AO_STRENGTH {n(ao.strength)}\n", OCCLUSION]

    def lit_parts(self, parts: list[str]) -> str:
        parts += self.occlusion_parts()
        parts += self.shadow_parts()
        if self.has_specular:
            parts.append(POW_DOUBLE if self.double else POW_SINGLE)
            parts.append(BLINN_PHONG)
        else:
            parts.append("real blinn_phong(vec3r n, vec3r l, vec3r v, real shininess) { return real(0.0); }\n")
        blocks = "".join(self.light_block(k, light) for k, light in enumerate(self.scene.lights))
        parts.append(
            "vec3r lit(vec3r p, vec3r n, vec3r v, int m, real delta) {  // light.lit\n"
            "    vec3r albedo = MAT_ALBEDO[m];\n"
            f"    vec3r colour = {self.ambient()} * albedo;\n"
            + self.shadowed("    vec3r origin = p + delta * n;\n")
            + blocks + "    return colour;\n}\n")
        parts.append(SURFACE)
        return self.surface_parts(parts)

    def surface_parts(self, parts: list[str]) -> str:
        """The mirror loop, or one lit surface; returns the hit's colour expression."""
        if self.has_mirrors:
            parts.append(self.mirrors())
            return "follow_mirrors(o, d, hit.t)"
        parts.append(LIT_SURFACE)
        return "lit_surface(p, d, hit.t)"

    def mirrors(self) -> str:
        """The mirror loop, its bounce rays marched as far as BOUNCE_REACH (escape.for_rays, where
        they do not step along the boxes and planes)."""
        return self.ray_reach("BOUNCE_REACH", escape.for_rays(self.scene) is not None) + MIRRORS

    def ray_reach(self, name: str, escapes: bool) -> str:
        """reach's #define, without the escape where the rays step along the boxes and planes
        (render.ray_escape: along.py ends them there already)."""
        return self.when_along(reach(name, False), reach(name, escapes))

    def camera(self) -> str:
        """The pixel rule; with anti-aliasing, the sub-pixel offset u_jitter (camera.sub_pixels)
        that each pass of gl.render_gl sets."""
        if self.scene.render.samples == 1:
            return CAMERA
        return ("uniform vec2r u_jitter;  // camera.sub_pixels: the offset from the pixel's centre\n"
                + CAMERA.replace("real(gl_FragCoord.x);", "real(gl_FragCoord.x) + u_jitter.x;")
                .replace("real(gl_FragCoord.y);", "real(gl_FragCoord.y) + u_jitter.y;"))

    def march_parts(self) -> list[str]:
        """The march, and where a primary or bounce ray may stop (escape.for_rays)."""
        way_out = escape.for_rays(self.scene)
        if way_out is None:
            return [self.march()]
        return [self.march(), self.when_along("", escape.glsl(way_out, False, self.lit, "ray_escape"))]

    def shadowed(self, text: str, otherwise: str = "") -> str:
        """``text`` where shadow rays are marched, else ``otherwise``."""
        return text if self.has_shadows else otherwise


def reach(name: str, escapes: bool) -> str:
    """How far a ray is marched: max_distance, or less where it has left the scene (escape.py)."""
    far = "min(u_max_distance, ray_escape(o, d, u_epsilon))" if escapes else "u_max_distance"
    return f"#define {name} {far}\n"


def counts(max_steps: int, max_bounces: int | None) -> str:
    """The loops' bounds as the shader reads them (a live page writes the same lines)."""
    return f"#define MAX_STEPS {max_steps}\n" + (f"#define MAX_BOUNCES {max_bounces}\n" if max_bounces else "")


def generate(scene: Scene, precision: str = "single", generator: type[Generator] = Generator) -> str:
    """The fragment shader for a scene (``generator``: a variant of the assembly)."""
    return generator(scene, precision).source()
