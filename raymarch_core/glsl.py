"""Scene -> one GLSL 330 fragment shader that mirrors the reference marcher.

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

from dataclasses import dataclass

from .compile import scene_root
from .csg import GLSL_SMIN, Operator
from .nodes import Node
from .render import used_materials
from .scene import Scene
from .transform import rotation_matrix

PRECISIONS = ("single", "double")


@dataclass(frozen=True)
class Literals:
    """Numbers written into the source: float literals, or double ones (``lf``)."""

    double: bool

    def num(self, x: float) -> str:
        text = repr(float(x))
        if "inf" in text or "nan" in text:
            raise ValueError(f"cannot write {x} into GLSL")
        if "." not in text and "e" not in text:
            text += ".0"
        return text + ("lf" if self.double else "")

    def vec(self, v) -> str:
        return f"vec3r({self.num(v[0])}, {self.num(v[1])}, {self.num(v[2])})"


HEADER_SINGLE = """#version 330 core
#define real float
#define vec2r vec2
#define vec3r vec3
"""
HEADER_DOUBLE = """#version 330 core
#extension GL_ARB_gpu_shader_fp64 : require
#define real double
#define vec2r dvec2
#define vec3r dvec3
"""

UNIFORMS = """
uniform vec3r u_origin;
uniform vec3r u_right;
uniform vec3r u_up;
uniform vec3r u_forward;
uniform real u_h;
uniform real u_aspect;
uniform real u_focus;
uniform vec2r u_size;
uniform vec3r u_background;
uniform real u_epsilon;
uniform real u_max_distance;
uniform real u_normal_epsilon;
uniform real u_soft_k;
uniform real u_relaxation;

layout(location = 0) out vec4 out_colour;  // linear RGB, A = primary hit
layout(location = 1) out vec4 out_aux;     // Z (t, +inf on a miss), steps
"""

COMMON = """
vec3r unit(vec3r v) { return v / length(v); }
"""

# --- lesson 1: camera.View.ray and march.march ------------------------------------
CAMERA = """
vec3r primary_direction() {  // camera.View.ray
    real i = real(gl_FragCoord.x);             // i + 0.5
    real j = u_size.y - real(gl_FragCoord.y);  // j + 0.5, rows counted from the top
    real x = (2.0 * i / u_size.x - 1.0) * u_aspect * u_h;
    real y = (1.0 - 2.0 * j / u_size.y) * u_h;
    return unit(x * u_right + y * u_up + u_forward);
}
"""

HIT_STRUCT = """
const int HIT = 0;
const int MISS = 1;
const int OUT_OF_STEPS = 2;

struct Hit { real t; int steps; int status; };
"""

MARCH = HIT_STRUCT + """
Hit march(vec3r o, vec3r d, real t_before) {  // march.march
    real t = 0.0;
    for (int step = 1; step <= MAX_STEPS; ++step) {
        real dist = scene_sdf(o + t * d);
        if (dist < THRESHOLD) return Hit(t, step, HIT);
        t += dist;
        if (t >= u_max_distance) return Hit(t, step, MISS);
    }
    return Hit(t, MAX_STEPS, OUT_OF_STEPS);
}
"""
MARCH_RELAXED = HIT_STRUCT + """
Hit march(vec3r o, vec3r d, real t_before) {  // march.march_relaxed
    real omega = u_relaxation;
    real t = 0.0;
    real step_length = 0.0;
    real d_prev = 0.0;
    for (int evaluation = 1; evaluation <= MAX_STEPS; ++evaluation) {
        real dist = scene_sdf(o + t * d);
        if (omega > 1.0 && dist + d_prev < step_length) {
            t += d_prev - step_length;
            step_length = d_prev;
            omega = 1.0;
            continue;
        }
        if (dist < THRESHOLD) return Hit(t, evaluation, HIT);
        step_length = omega * dist;
        d_prev = dist;
        t += step_length;
        if (t >= u_max_distance) return Hit(t, evaluation, MISS);
    }
    return Hit(t, MAX_STEPS, OUT_OF_STEPS);
}
"""
THRESHOLD_ABSOLUTE = "u_epsilon"
THRESHOLD_RELATIVE = "u_epsilon * t_before + u_epsilon * t"

# --- lesson 3: light.py ------------------------------------------------------------
NORMAL = """
vec3r estimate_normal(vec3r p, vec3r fallback) {  // light.estimate_normal
    real h = u_normal_epsilon;
    real gx = scene_sdf(vec3r(p.x + h, p.y, p.z)) - scene_sdf(vec3r(p.x - h, p.y, p.z));
    real gy = scene_sdf(vec3r(p.x, p.y + h, p.z)) - scene_sdf(vec3r(p.x, p.y - h, p.z));
    real gz = scene_sdf(vec3r(p.x, p.y, p.z + h)) - scene_sdf(vec3r(p.x, p.y, p.z - h));
    real g = sqrt(gx * gx + gy * gy + gz * gz);
    if (g == 0.0) return fallback;
    return vec3r(gx / g, gy / g, gz / g);
}
"""

HARD_SHADOW = """
real shadow(vec3r o, vec3r l, real t_max, real delta) {  // light.hard_shadow
    real hit = 0.25 * delta;
    real t = delta;
    for (int i = 0; i < MAX_STEPS; ++i) {
        if (t >= t_max) return real(1.0);
        real d = scene_sdf(o + t * l);
        if (d < hit) return real(0.0);
        t += d;
    }
    return real(1.0);
}
"""

SOFT_SHADOW = """
real shadow(vec3r o, vec3r l, real t_max, real delta) {  // light.soft_shadow
    real hit = 0.25 * delta;
    real t = delta;
    real s = 1.0;
    for (int i = 0; i < MAX_STEPS; ++i) {
        if (t >= t_max) break;
        real d = scene_sdf(o + t * l);
        if (d < hit) return real(0.0);
        real penumbra = u_soft_k * d / t;
        if (penumbra < s) s = penumbra;
        t += d;
    }
    return s;
}
"""

POW_SINGLE = "real power(real x, real y) { return pow(x, y); }\n"
POW_DOUBLE = "real power(real x, real y) { return real(pow(float(x), float(y))); }  // no pow for double\n"

BLINN_PHONG = """
real blinn_phong(vec3r n, vec3r l, vec3r v, real shininess) {  // light.blinn_phong
    vec3r half_vector = l + v;
    if (length(half_vector) == 0.0) return real(0.0);
    return power(max(dot(n, unit(half_vector)), 0.0), shininess);
}
"""

SURFACE = """
vec3r surface(vec3r p, vec3r d, real path, out real rho, out vec3r n, out real delta) {  // render.surface
    delta = 4.0 * max(EPSILON_AT_HIT, u_normal_epsilon);  // light.surface_offset
    vec3r v = -d;
    n = estimate_normal(p, v);
    int m = scene_material(p);
    rho = MAT_REFLECTIVITY[m];
    return lit(p, n, v, m, delta);
}
"""

# --- lesson 4: reflect.follow_mirrors ----------------------------------------------
MIRRORS = """
vec3r reflect_ray(vec3r d, vec3r n) {  // reflect.reflect
    real k = 2.0 * dot(d, n);
    return d - k * n;
}

vec3r follow_mirrors(vec3r o, vec3r d, real t) {  // reflect.follow_mirrors
    vec3r colour = vec3r(0.0);
    real w = 1.0;
    real path = 0.0;
    for (int bounce = 0; bounce <= MAX_BOUNCES; ++bounce) {
        vec3r p = o + t * d;
        path += t;
        real rho;
        vec3r n;
        real delta;
        vec3r local = surface(p, d, path, rho, n, delta);
        if (rho == 0.0 || bounce == MAX_BOUNCES) return colour + w * local;
        real keep = w * (1.0 - rho);
        colour = colour + keep * local;
        w *= rho;
        o = p + delta * n;
        d = reflect_ray(d, n);
        Hit h = march(o, d, path);
        if (h.status != HIT) break;
        t = h.t;
    }
    return colour + w * u_background;
}
"""

MAIN = """
void main() {
    vec3r o = u_origin;
    vec3r d = primary_direction();
    Hit hit = march(o, d, 0.0);
    if (hit.status != HIT) {
        vec3r miss = MISS_COLOUR;
        out_colour = vec4(vec3(miss), 0.0);
        out_aux = vec4(uintBitsToFloat(0x7F800000u), float(hit.steps), 0.0, 0.0);
        return;
    }
    vec3r p = o + hit.t * d;
    vec3r colour = HIT_COLOUR;
    out_colour = vec4(vec3(colour), 1.0);
    out_aux = vec4(float(hit.t), float(hit.steps), 0.0, 0.0);
}
"""

SHADE_NORMAL = """
vec3r shade_normal(vec3r n) { return vec3r(0.5 * (n.x + 1.0), 0.5 * (n.y + 1.0), 0.5 * (n.z + 1.0)); }
"""

# --- the general shader: every feature in, picked by uniforms (a benchmark baseline)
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
GENERAL_KINDS = ("", "branching", "eager")
GENERAL_SETTINGS = {"u_shading": ("mask", "depth", "steps", "flat", "normals", "lit"),
                    "u_shadows": ("none", "hard", "soft")}

HIT_COLOURS = {  # render._hit_colour, per shading
    "mask": "vec3r(1.0)",
    "depth": "vec3r(u_focus / (u_focus + hit.t))",
    "steps": "vec3r(real(hit.steps) / real(MAX_STEPS))",
    "flat": "MAT_ALBEDO[scene_material(p)]",
    "normals": "shade_normal(estimate_normal(p, -d))",
}


class Generator:
    """Writes the shader of one scene at one precision."""

    def __init__(self, scene: Scene, precision: str = "single", general: str = "") -> None:
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        self.scene = scene
        self.double = precision == "double"
        self.lit = Literals(self.double)
        self.root = scene_root(scene)
        self.functions: list[str] = []
        self.ids: dict[int, int] = {}
        self.material_functions = 0
        if general not in GENERAL_KINDS:
            raise ValueError(f"general must be one of {GENERAL_KINDS}, got {general!r}")
        self.general = general
        """"": specialised.  "branching": every feature compiled in, picked at run time by
        uniforms.  "eager": every stage computed on every hit, then one kept."""

    # --- the SDF tree: one function per node ---------------------------------------
    def helpers(self) -> list[str]:
        """The helper functions of the node types (and smin) that the scene uses, once each."""
        found: list[str] = []
        for node in self.scene.nodes():
            for text in (node.glsl_source(), GLSL_SMIN if getattr(node, "smooth", 0.0) > 0.0 else ""):
                if text and text not in found:
                    found.append(text)
        return found

    def node_function(self, node: Node) -> str:
        """Emit ``real n<k>(vec3r p)`` for a node (children first); return its name."""
        if id(node) in self.ids:
            return f"n{self.ids[id(node)]}"
        children = [self.node_function(child) for child in node.children]
        k = self.ids[id(node)] = len(self.ids)
        q, prelude = self.local_point(node)
        if isinstance(node, Operator):  # folded left as statements: a long nested expression compiles slowly
            prelude += f"    real d = {children[0]}({q});\n"
            for child in children[1:]:
                prelude += f"    d = {node.glsl('d', f'{child}({q})', self.lit)};\n"
            expr = "d"
        else:
            expr = node.glsl(q, self.lit)
        if node.has_transform and (node.scale != 1.0 or node.rotate != (0.0, 0.0, 0.0)):
            expr = f"{self.lit.num(node.scale)} * ({expr})"
        self.functions.append(f"real n{k}(vec3r p) {{  // {node.type_name}\n{prelude}    return {expr};\n}}\n")
        return f"n{k}"

    def local_point(self, node: Node, always_matrix: bool = False) -> tuple[str, str]:
        """transform.transformed / transform.to_local: (point expression, statements)."""
        if not node.has_transform:
            return "p", ""
        t = self.lit.vec(node.translate)
        if node.scale == 1.0 and node.rotate == (0.0, 0.0, 0.0) and not always_matrix:
            return "q", f"    vec3r q = p - {t};\n"
        (a, b, c), (d, e, f), (g, h, i) = rotation_matrix(*node.rotate)
        n, inv = self.lit.num, self.lit.num(1.0 / node.scale)
        return "q", (
            f"    vec3r x = p - {t};\n"
            f"    vec3r q = vec3r(({n(a)} * x.x + {n(d)} * x.y + {n(g)} * x.z) * {inv},\n"
            f"                    ({n(b)} * x.x + {n(e)} * x.y + {n(h)} * x.z) * {inv},\n"
            f"                    ({n(c)} * x.x + {n(f)} * x.y + {n(i)} * x.z) * {inv});\n"
        )

    # --- materials: compile.compile_material ---------------------------------------
    def material_expr(self, node: Node | None, p: str) -> str:
        if node is None or node.material is not None or not node.children:
            return str(self.scene.material_index(node.material if node is not None else None))
        k = self.material_functions
        self.material_functions += 1
        q, prelude = self.local_point(node, always_matrix=True)
        children = [self.node_function(child) for child in node.children]
        sa, sb, _ = node.signs
        lines = [prelude]
        for c, name in enumerate(children):
            sign = sa if c == 0 else sb
            lines.append(f"    real v{c} = {'-' if sign < 0 else ''}{name}({q});\n")
        lines.append("    int best = 0;\n    real least = v0;\n")
        for c in range(1, len(children)):
            lines.append(f"    if (v{c} < least) {{ best = {c}; least = v{c}; }}\n")
        for c, child in enumerate(node.children):
            lines.append(f"    if (best == {c}) return {self.material_expr(child, q)};\n")
        lines.append("    return 0;\n")
        name = f"m{k}"
        self.functions.append(f"int {name}(vec3r p) {{  // material of {node.type_name}\n{''.join(lines)}}}\n")
        return f"{name}({p})"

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
        shadow = "shadow(origin, l, t_max, delta)" if self.has_shadows else "1.0"
        return (f"    {{  // light {k}: {light.type}\n{find_l}"
                "        real n_dot_l = dot(n, l);\n"
                "        if (n_dot_l > 0.0) {\n"
                f"            real s = {shadow};\n"
                "            real spec = MAT_SPECULAR[m] > 0.0 ? "
                "MAT_SPECULAR[m] * blinn_phong(n, l, v, MAT_SHININESS[m]) : 0.0;\n"
                f"            real w = s * {self.lit.num(light.intensity)};\n"
                f"            colour += w * {self.lit.vec(light.color)} * "
                "(MAT_DIFFUSE[m] * albedo * n_dot_l + spec);\n"
                "        }\n    }\n")

    @property
    def has_shadows(self) -> bool:
        return self.general or (bool(self.scene.lights) and self.scene.render.shadows != "none")

    @property
    def has_mirrors(self) -> bool:
        if self.general:
            return True
        r = self.scene.render
        mats = self.scene.materials
        return (r.shading == "lit" and r.max_bounces > 0
                and any(mats[k].reflectivity > 0.0 for k in used_materials(self.scene)))

    # --- the whole shader ----------------------------------------------------------
    def source(self) -> str:
        r = self.scene.render
        shading = "general" if self.general else r.shading
        parts = [HEADER_DOUBLE if self.double else HEADER_SINGLE, UNIFORMS]
        parts.append(f"const int MAX_STEPS = {r.max_steps};\n")
        if self.general:
            parts.append(GENERAL_UNIFORMS)
        elif self.has_mirrors:
            parts.append(f"const int MAX_BOUNCES = {r.max_bounces};\n")
        if not self.general:
            threshold = THRESHOLD_RELATIVE if r.relative_epsilon else THRESHOLD_ABSOLUTE
            parts.append(f"#define THRESHOLD ({threshold})\n")
            if shading == "lit":
                eps_hit = "u_epsilon * path" if r.relative_epsilon else "u_epsilon"
                parts.append(f"#define EPSILON_AT_HIT ({eps_hit})\n")
        parts.append(COMMON)
        parts += self.helpers()

        if self.root is None:
            sdf = "real scene_sdf(vec3r p) { return real(1e30); }\n"
        else:
            sdf = f"real scene_sdf(vec3r p) {{ return {self.node_function(self.root)}(p); }}\n"
        needs_material = shading in ("flat", "lit", "general")
        material = ""
        if needs_material:
            material = f"int scene_material(vec3r p) {{ return {self.material_expr(self.root, 'p')}; }}\n"
        parts += self.functions
        parts.append(sdf)
        if needs_material:
            parts.append(self.material_constants())
            parts.append(material)
        parts += [CAMERA, MARCH_RELAXED if self.general or r.relaxation != 1.0 else MARCH]

        if shading in ("normals", "lit", "general"):
            parts.append(NORMAL)
        if shading in ("normals", "general"):
            parts.append(SHADE_NORMAL)
        if shading in ("lit", "general"):
            lit_colour = self.lit_parts(parts)
        if self.general:
            parts.append(GENERAL_HIT_COLOUR[self.general])
            hit_colour, miss = "hit_colour(o, d, p, hit)", f"(u_shading == 2 ? {HIT_COLOURS['steps']} : u_background)"
        else:
            hit_colour = lit_colour if shading == "lit" else HIT_COLOURS[shading]
            miss = HIT_COLOURS["steps"] if shading == "steps" else "u_background"
        parts.append(MAIN.replace("MISS_COLOUR", miss).replace("HIT_COLOUR", hit_colour))
        return "".join(parts)

    def lit_parts(self, parts: list[str]) -> str:
        if self.general:
            parts += [HARD_SHADOW.replace("real shadow(", "real hard_shadow("),
                      SOFT_SHADOW.replace("real shadow(", "real soft_shadow("), GENERAL_SHADOW]
        elif self.has_shadows:
            parts.append(HARD_SHADOW if self.scene.render.shadows == "hard" else SOFT_SHADOW)
        if self.general or (any(m.specular > 0.0 for m in self.scene.materials) and self.scene.lights):
            parts.append(POW_DOUBLE if self.double else POW_SINGLE)
            parts.append(BLINN_PHONG)
        else:
            parts.append("real blinn_phong(vec3r n, vec3r l, vec3r v, real shininess) { return real(0.0); }\n")
        blocks = "".join(self.light_block(k, light) for k, light in enumerate(self.scene.lights))
        parts.append(
            "vec3r lit(vec3r p, vec3r n, vec3r v, int m, real delta) {  // light.lit\n"
            "    vec3r albedo = MAT_ALBEDO[m];\n"
            "    vec3r colour = MAT_AMBIENT[m] * albedo;\n"
            + ("    vec3r origin = p + delta * n;\n" if self.has_shadows else "")
            + blocks + "    return colour;\n}\n")
        parts.append(SURFACE)
        if self.has_mirrors:
            parts.append(MIRRORS)
            return "follow_mirrors(o, d, hit.t)"
        parts.append(LIT_SURFACE)
        return "lit_surface(p, d, hit.t)"


def generate(scene: Scene, precision: str = "single", general: str = "") -> str:
    """The fragment shader for a scene.  ``general`` ("branching" or "eager") compiles every
    feature in and picks them at run time from uniforms: the unspecialised baselines of
    the benchmarks, which render the same image."""
    return Generator(scene, precision, general).source()


def probe_source(scene: Scene) -> str:
    """A float32 shader that writes scene_sdf at points read from a texture (for tests):
    fragment (i, j) reads texel (i, j) of ``u_points`` and writes its distance."""
    g = Generator(scene, "single")
    root = g.node_function(g.root) if g.root is not None else None
    body = f"return {root}(p);" if root else "return real(1e30);"
    return (HEADER_SINGLE + "uniform sampler2D u_points;\nout vec4 out_value;\n" + "".join(g.helpers())
            + "".join(g.functions) + f"real scene_sdf(vec3r p) {{ {body} }}\n"
            "void main() {\n"
            "    vec3 p = texelFetch(u_points, ivec2(gl_FragCoord.xy), 0).xyz;\n"
            "    out_value = vec4(scene_sdf(p), 0.0, 0.0, 0.0);\n}\n")


LIT_SURFACE = """
vec3r lit_surface(vec3r p, vec3r d, real t) {
    real rho;
    vec3r n;
    real delta;
    return surface(p, d, t, rho, n, delta);
}
"""

VERTEX_SHADER = """#version 330 core
void main() {  // one triangle that covers the screen
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""
