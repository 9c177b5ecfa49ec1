"""The GLSL templates of the fast path, each beside the Python function it mirrors.

Written with the types ``real``, ``vec2r`` and ``vec3r`` (float or double, per the
header); glsl/__init__.py picks the ones a scene needs and fills in its constants.
The lesson READMEs show some of these beside their Python (tools/sync_excerpts.py).

**The double-precision rules.**  The same text compiles as float and as double, and the
double shader must match the float64 reference to double precision, so every piece of GLSL
here and in the node types' faces keeps two rules (tests/test_glsl_rules.py checks them):

- no ``sin``, ``cos`` (or other transcendental) call: GL_ARB_gpu_shader_fp64 has none for
  double; write them out (operators.SIN_COS), or use sqrt, which it has (the one text that
  differs by precision: in float a turn calls float's own sin and cos, which llvmpipe draws faster);
- no decimal literal that float and double would round differently from the reference's
  value: a literal of more than 8 significant digits is a float-exact binary fraction
  (the pieces of pi / 2 in SIN_COS), or is written as an expression (``sqrt(real(3.0))``).
  The one exception, 2 / pi in SIN_COS, only picks the quadrant, where either rounding
  gives the same sine and cosine.
"""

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
"""


OUTPUTS = """
layout(location = 0) out vec4 out_colour;  // linear RGB, A = primary hit
layout(location = 1) out vec4 out_aux;     // Z (t, +inf on a miss), steps
"""


COMMON = """
vec3r unit(vec3r v) { return v / length(v); }
"""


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
Hit march(vec3r o, vec3r d, real t_before, real t_far) {  // march.march
    real t = 0.0;
    for (int step = 1; step <= MAX_STEPS; ++step) {
        real dist = scene_sdf(o + t * d);
        if (dist < THRESHOLD) return Hit(t, step, HIT);
        t += dist;
        if (t >= t_far) return Hit(t, step, MISS);
    }
    return Hit(t, MAX_STEPS, OUT_OF_STEPS);
}
"""


MARCH_OVERLAPPING = HIT_STRUCT + """
Hit march(vec3r o, vec3r d, real t_before, real t_far) {  // march.MIRRORED
    bool longer_steps = LONGER_STEPS;
    real t = 0.0;
    real step_length = 0.0;
    real d_prev = 0.0;
    for (int evaluation = 1; evaluation <= MAX_STEPS; ++evaluation) {
        real dist = scene_sdf(o + t * d);
        if (longer_steps && dist + d_prev < step_length) {
            t += d_prev - step_length;
            step_length = d_prev;
            longer_steps = false;
            continue;
        }
        if (dist < THRESHOLD) return Hit(t, evaluation, HIT);
        if (t + dist >= t_far) return Hit(t + dist, evaluation, MISS);
        step_length = longer_steps ? LONGER : dist;
        d_prev = dist;
        t += step_length;
        if (t >= u_max_distance) return Hit(t, evaluation, MISS);
    }
    return Hit(t, MAX_STEPS, OUT_OF_STEPS);
}
"""
"""march._march_overlapping; LONGER is the step while successive spheres overlap."""


MARCH_RELAXED = (MARCH_OVERLAPPING.replace("MIRRORED", "march_relaxed")
                 .replace("LONGER_STEPS", "u_relaxation > 1.0").replace("LONGER", "u_relaxation * dist"))


MARCH_ENHANCED = (MARCH_OVERLAPPING.replace("MIRRORED", "march_enhanced").replace("LONGER_STEPS", "true")
                  .replace("LONGER", "(step_length == 0.0 ? dist : max(0.9 * 2.0 * dist / "
                                     "(1.0 + clamp((d_prev - dist) / step_length, real(0.0), real(1.0))), dist))"))


THRESHOLD_ABSOLUTE = "u_epsilon"


THRESHOLD_RELATIVE = "u_epsilon * t_before + u_epsilon * t"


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


RELAXED_SHADOW = """
real shadow(vec3r o, vec3r l, real t_max, real delta) {  // light.relaxed_shadow
    real hit = 0.25 * delta;
    real t = delta;
    real step_length = 0.0;
    real f_prev = 0.0;
    bool longer = u_relaxation > 1.0;
    real s = 1.0;
    for (int i = 0; i < MAX_STEPS; ++i) {
        real f = scene_sdf(o + t * l);
        if (longer && f + f_prev < step_length) {
            t += f_prev - step_length;
            step_length = f_prev;
            longer = false;
            continue;
        }
        if (t >= t_max) break;
        if (f < hit) return real(0.0);
PENUMBRA        if (t + f >= t_max) break;
        step_length = longer ? u_relaxation * f : f;
        f_prev = f;
        t += step_length;
    }
    return s;
}
"""
"""light.relaxed_shadow; PENUMBRA is the soft shadow's line, or nothing for a hard one."""

RELAXED_HARD_SHADOW = RELAXED_SHADOW.replace("PENUMBRA", "")
RELAXED_SOFT_SHADOW = RELAXED_SHADOW.replace("PENUMBRA", "        if (u_soft_k * f / t < s) s = u_soft_k * f / t;\n")


OCCLUSION = """
real occlusion(vec3r p, vec3r n) {  // light.ambient_occlusion
    real total = 0.0;
    real weight = 0.5;
    for (int i = 1; i <= AO_SAMPLES; ++i) {
        real h = real(i) * AO_STEP;
        total += weight * (h - scene_sdf(p + h * n));
        weight *= 0.5;
    }
    return clamp(1.0 - AO_STRENGTH * total / AO_STEP, real(0.0), real(1.0));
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
        Hit h = march(o, d, path, BOUNCE_REACH);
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
    Hit hit = march(o, d, 0.0, PRIMARY_REACH);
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


HIT_COLOURS = {  # render._hit_colour, per shading
    "mask": "vec3r(1.0)",
    "depth": "vec3r(u_focus / (u_focus + hit.t))",
    "steps": "vec3r(real(hit.steps) / real(MAX_STEPS))",
    "flat": "MAT_ALBEDO[scene_material(p)]",
    "normals": "shade_normal(estimate_normal(p, -d))",
}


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
